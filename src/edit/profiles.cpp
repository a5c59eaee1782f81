// Profile sums of one channel (eq. 3-4 numerics): the per-point tables that make a sum over the
// window cost a few operations per entry, and the optional cache of f_x . h_{x+d}.
#include "edit/profiles.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "edit/parallel.hpp"

namespace lucent::edit {

void hats_sorted(const RadialKnots& knots, const double* r, int n, RadialKnots::Hat* out) {
  const int S = knots.size();
  const std::vector<float>& k = knots.radii();
  int s = 0;
  for (int j = 0; j < n; ++j) {
    // Same cases as RadialKnots::hat(): the last knot still carries its value, beyond it nothing.
    if (r[j] >= k[std::size_t(S - 1)]) {
      out[j] = r[j] <= k[std::size_t(S - 1)] * (1 + 1e-6) ? RadialKnots::Hat{S - 2, 0.0f, 1.0f}
                                                          : RadialKnots::Hat{S - 2, 0.0f, 0.0f};
      continue;
    }
    const float rf = static_cast<float>(r[j]);
    while (s + 1 < S - 1 && rf >= k[std::size_t(s + 1)]) ++s;  // largest s with r_s <= r
    const double t = (r[j] - k[std::size_t(s)]) / (k[std::size_t(s + 1)] - k[std::size_t(s)]);
    out[j] = {s, static_cast<float>(1 - t), static_cast<float>(t)};
  }
}

WindowRadii::WindowRadii(const Window& win, const RadialKnots& knots) {
  const int K = win.size();
  radius.resize(static_cast<std::size_t>(K));
  hat.resize(static_cast<std::size_t>(K));
  distinct_index.resize(static_cast<std::size_t>(K));
  for (int k = 0; k < K; ++k) {
    radius[std::size_t(k)] = std::hypot(double(win.dx(k)), double(win.dy(k)));
    hat[std::size_t(k)] = knots.hat(radius[std::size_t(k)]);
  }
  distinct = radius;
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  for (int k = 0; k < K; ++k)
    distinct_index[std::size_t(k)] = static_cast<int>(
        std::lower_bound(distinct.begin(), distinct.end(), radius[std::size_t(k)]) - distinct.begin());
}

ChannelProfiles::ChannelProfiles(const Model& m, int c, bool cache, int threads)
    : m_(m),
      c_(c),
      W_(m.width()),
      H_(m.height()),
      R_(m.radius()),
      K_(m.window().size()),
      T_(m.terms()),
      S_(m.knot_count()),
      subedit_(m.kind() == ModelKind::SubEdit || m.terms() == 0),
      radii_(m.window(), m.knots()) {
  if (subedit_) return;
  const Factors& f = m.factors(c);
  const int N = m.points();
  Ht_.resize(std::size_t(N) * T_);
  for (int t = 0; t < T_; ++t)
    for (int j = 0; j < N; ++j) Ht_[std::size_t(j) * T_ + t] = f.h(t, j);
  if (!cache) return;
  cache_.resize(std::size_t(N) * K_);
  parallel_for(N, threads, [&](int b, int e) {
    for (int i = b; i < e; ++i) compute_row(i, cache_.data() + std::size_t(i) * K_);
  });
}

void ChannelProfiles::q_row(int i, float* out) const {
  if (!cache_.empty())
    std::copy_n(cache_.data() + std::size_t(i) * K_, K_, out);
  else
    compute_row(i, out);
}

void ChannelProfiles::compute_row(int i, float* out) const {
  const int x = i % W_, y = i / W_, side = 2 * R_ + 1;
  std::fill(out, out + K_, 0.0f);
  if (subedit_) return;
  const float* fi = m_.factors(c_).F.data() + std::size_t(i) * T_;
  for (int dy = std::max(-R_, -y); dy <= std::min(R_, H_ - 1 - y); ++dy)
    for (int dx = std::max(-R_, -x); dx <= std::min(R_, W_ - 1 - x); ++dx) {
      const float* h = Ht_.data() + (std::size_t(y + dy) * W_ + (x + dx)) * T_;
      float s = 0;  // float accumulation vectorises; T terms of similar size (as fit/recon.hpp)
      for (int t = 0; t < T_; ++t) s += fi[t] * h[t];
      out[(dy + R_) * side + dx + R_] = s;
    }
}

void ChannelProfiles::scale_row(int i, float factor) {
  if (cache_.empty()) return;
  float* row = cache_.data() + std::size_t(i) * K_;
  for (int k = 0; k < K_; ++k) row[k] *= factor;
}

double ChannelProfiles::g_at(const float* v, const RadialKnots::Hat& h) const {
  if (!subedit_ || m_.kind() == ModelKind::Ours) return std::max(0.0, double(h.w0) * v[h.s] + double(h.w1) * v[h.s + 1]);
  // SubEdit interpolates sqrt P (Model::radial).
  const double u = double(h.w0) * std::sqrt(double(v[h.s])) + double(h.w1) * std::sqrt(double(v[h.s + 1]));
  return u * u;
}

ChannelProfiles::Scratch ChannelProfiles::scratch() const {
  Scratch w;
  w.q.resize(static_cast<std::size_t>(K_));
  const std::size_t nd = radii_.distinct.size();
  w.r.resize(nd);
  w.g.resize(nd);
  w.hats.resize(nd);
  return w;
}

ChannelProfiles::Sums ChannelProfiles::sums(int i, double s, Scratch& w) const {
  const int x = i % W_, y = i / W_, side = 2 * R_ + 1;
  const float* v = m_.iso(c_, i);
  const int y_lo = std::max(-R_, -y), y_hi = std::min(R_, H_ - 1 - y);
  const int x_lo = std::max(-R_, -x), x_hi = std::min(R_, W_ - 1 - x);
  const float* q = w.q.data();
  if (!subedit_) {
    if (!cache_.empty())
      q = cache_.data() + std::size_t(i) * K_;
    else
      compute_row(i, w.q.data());
  }
  Sums out;
  if (s == 1.0) {
    // P(d) = G(|d|) f_i . h_{i+d}: the hats of the window serve every point.
    for (int dy = y_lo; dy <= y_hi; ++dy)
      for (int dx = x_lo; dx <= x_hi; ++dx) {
        const int k = (dy + R_) * side + dx + R_;
        const double p = g_at(v, radii_.hat[std::size_t(k)]) * (subedit_ ? 1.0 : double(q[k]));
        out.sum += p;
        out.first += radii_.radius[std::size_t(k)] * p;
      }
    return out;
  }
  // P'(d) = 1/s^2 G(|d|/s) (f_i . h)(x + d/s): G per distinct radius, bilinear weights per row and
  // column (the same arithmetic as Model::profile, which samples H bilinearly at x + d/s).
  const int nd = static_cast<int>(radii_.distinct.size());
  double* g = w.g.data();
  for (int j = 0; j < nd; ++j) w.r[std::size_t(j)] = radii_.distinct[std::size_t(j)] / s;
  hats_sorted(m_.knots(), w.r.data(), nd, w.hats.data());
  for (int j = 0; j < nd; ++j) g[j] = g_at(v, w.hats[std::size_t(j)]);
  const double inv = 1.0 / s, inv2 = inv * inv, lim = R_ + 1e-9;
  auto q_at = [&](int ox, int oy) -> double {  // relative offset, 0 beyond the window / sample
    if (ox < -R_ || ox > R_ || oy < -R_ || oy > R_) return 0.0;
    return q[(oy + R_) * side + ox + R_];
  };
  for (int dy = y_lo; dy <= y_hi; ++dy) {
    const double ey = dy * inv;
    if (std::fabs(ey) > lim) continue;
    const double fy = std::floor(y + ey);
    const int oy = static_cast<int>(fy) - y;
    const double ty = (y + ey) - fy;
    for (int dx = x_lo; dx <= x_hi; ++dx) {
      const double ex = dx * inv;
      if (std::fabs(ex) > lim) continue;
      const int k = (dy + R_) * side + dx + R_;
      const double gk = g[radii_.distinct_index[std::size_t(k)]];
      if (gk == 0) continue;
      double qv = 1.0;
      if (!subedit_) {
        const double fx = std::floor(x + ex);
        const int ox = static_cast<int>(fx) - x;
        const double tx = (x + ex) - fx;
        qv = (1 - ty) * ((1 - tx) * q_at(ox, oy) + (tx != 0 ? tx * q_at(ox + 1, oy) : 0.0));
        if (ty != 0) qv += ty * ((1 - tx) * q_at(ox, oy + 1) + (tx != 0 ? tx * q_at(ox + 1, oy + 1) : 0.0));
      }
      const double p = inv2 * gk * qv;
      out.sum += p;
      out.first += radii_.radius[std::size_t(k)] * p;
    }
  }
  return out;
}

}  // namespace lucent::edit
