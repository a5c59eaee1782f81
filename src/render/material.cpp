// R^_d lookups for pass 2 (see material.hpp): the double CPU evaluation (reference of the
// kernel's material functions in kernels/integrate.cl) and the packing of the device tables.
#include "render/material.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "lucent/error.hpp"

namespace lucent {

MaterialGeometry RenderMaterial::geometry() const {
  if (sample) return MaterialGeometry::of(*sample);
  if (model) return MaterialGeometry::of(*model);
  return {};
}

std::string RenderMaterial::kind() const {
  if (sample) return "measured";
  if (model) return model->kind() == ModelKind::SubEdit ? "subedit" : "ours";
  return "none";
}

}  // namespace lucent

namespace lucent::render {

MaterialGeometry checked_geometry(const RenderMaterial& m) {
  if ((m.sample == nullptr) == (m.model == nullptr))
    throw InputError("", "material", "a render material needs exactly one of a sample or a model");
  const MaterialGeometry g = m.geometry();
  if (g.width <= 0 || g.height <= 0 || !(g.pitch_mm > 0)) throw InputError("", "material", "the material is empty");
  return g;
}

MaterialEval::MaterialEval(const RenderMaterial& m) : model_(m.model), sample_(m.sample) {
  const MaterialGeometry g = checked_geometry(m);
  W_ = g.width, H_ = g.height, R_ = g.radius;
  double smax = 1;
  if (model_) {
    kind_ = model_->kind() == ModelKind::SubEdit ? MaterialKind::SubEdit : MaterialKind::Ours;
    for (int c = 0; c < kChannels; ++c)
      for (float s : model_->edits.range_scale[c]) smax = std::max(smax, double(s));
  } else {
    kind_ = MaterialKind::Measured;
  }
  support_px_ = (R_ + 0.5) * std::sqrt(2.0) * smax;
}

double MaterialEval::reflect(double q, int n) const {
  if (n == 1) return 0;
  const double period = 2.0 * (n - 1);
  q = std::fmod(std::fabs(q), period);
  return q > n - 1 ? period - q : q;
}

template <class At>
double MaterialEval::at_exit(int m, double ex, double ey, At at) const {
  const double qx = reflect(m % W_ + ex, W_), qy = reflect(double(m / W_) + ey, H_);
  const int x0 = int(std::floor(qx)), y0 = int(std::floor(qy));
  const double tx = qx - x0, ty = qy - y0;
  double sum = 0;
  for (int b = 0; b < 2; ++b)
    for (int a2 = 0; a2 < 2; ++a2) {
      const double w = (a2 ? tx : 1 - tx) * (b ? ty : 1 - ty);
      if (w == 0) continue;
      sum += w * at(std::min(y0 + b, H_ - 1) * W_ + std::min(x0 + a2, W_ - 1));
    }
  return sum;
}

double MaterialEval::profile(int c, int m, double dx, double dy) const {
  const Model& md = *model_;
  const double a = md.edits.albedo(c, m), s = md.edits.range(c, m);
  const double ex = dx / s, ey = dy / s;  // P'_x(d) = a / s^2 P_x(d / s)  (DESIGN §1.4)
  if (std::fabs(ex) > R_ + 0.5 || std::fabs(ey) > R_ + 0.5) return 0;
  // Beyond the last knot (R sqrt 2) the corner pixels' outer halves keep its value.
  const double g =
      md.radial(c, m, std::min(std::sqrt(ex * ex + ey * ey), double(md.knots().radius(md.knot_count() - 1))));
  if (kind_ == MaterialKind::SubEdit || md.terms() == 0) return a / (s * s) * g;
  const Factors& fac = md.factors(c);
  const double fh = at_exit(m, ex, ey, [&](int j) { return fac.fh(m, j); });  // f_x . h_{x + d} (eq. 3)
  return a / (s * s) * g * fh;
}

double MaterialEval::measured(int c, int m, double dx, double dy) const {
  if (std::fabs(dx) > R_ + 0.5 || std::fabs(dy) > R_ + 0.5) return 0;
  const int x = m % W_, y = m / W_;
  // An exit past the sample's edge has no data: x's response at the mirrored offset (same
  // distance, the direction reflected at the edge) stands for it.
  const double ex = (x + dx < 0 || x + dx > W_ - 1) ? -dx : dx, ey = (y + dy < 0 || y + dy > H_ - 1) ? -dy : dy;
  const int x0 = int(std::floor(ex)), y0 = int(std::floor(ey));
  const double tx = ex - x0, ty = ey - y0;
  const Window win = sample_->window();
  double v = 0;
  for (int b = 0; b < 2; ++b)
    for (int a = 0; a < 2; ++a) {
      const double w = (a ? tx : 1 - tx) * (b ? ty : 1 - ty);
      if (w == 0) continue;
      const int ox = std::clamp(x0 + a, std::max(-R_, -x), std::min(R_, W_ - 1 - x));
      const int oy = std::clamp(y0 + b, std::max(-R_, -y), std::min(R_, H_ - 1 - y));
      v += w * sample_->at(c, m, win.index(ox, oy));
    }
  return v;
}

bool MaterialEval::straddles_edge(int m, double dx, double dy, double rho) const {
  double lo = R_ + 0.5, hi = R_ + 0.5;
  if (model_ && !model_->edits.identity()) {
    double smin = 1e300, smax = 0;
    for (int c = 0; c < kChannels; ++c) {
      // The kernel stores 1 / s in float; the band edges follow from it.
      const double s = 1.0 / double(1.0f / model_->edits.range(c, m));
      smin = std::min(smin, s), smax = std::max(smax, s);
    }
    lo = (R_ + 0.5) * smin, hi = (R_ + 0.5) * smax;
  }
  const double ax = std::fabs(dx), ay = std::fabs(dy);
  return (ax > lo - rho && ax < hi + rho && ay < hi + rho) || (ay > lo - rho && ay < hi + rho && ax < hi + rho);
}

std::array<double, 3> MaterialEval::pair(int mi, double dix, double diy, int mo, double dox, double doy) const {
  std::array<double, 3> r{};
  for (int c = 0; c < kChannels; ++c) {
    if (kind_ == MaterialKind::Measured) {
      r[c] = 0.5 * (measured(c, mi, dix, diy) + measured(c, mo, dox, doy));
    } else {
      const double pi = profile(c, mi, dix, diy), po = profile(c, mo, dox, doy);
      r[c] = std::sqrt(std::max(0.0, pi) * std::max(0.0, po));  // eq. 3
    }
  }
  return r;
}

// The hat weights of radius r on the knots as integrate.cl's hat_interp finds them: interval s,
// fraction u (r at or past the last knot: the last value).
static void knot_interval(const RadialKnots& k, double r, int* s, double* u) {
  const int S = k.size();
  if (r >= k.radius(S - 1)) {
    *s = S - 2, *u = 1;
    return;
  }
  int i = 0;
  for (int j = 1; j < S - 1; ++j) i += r >= k.radius(j);
  *s = i, *u = (r - k.radius(i)) / (double(k.radius(i + 1)) - k.radius(i));
}

double MaterialEval::node_source(int c, const double* mean, int m, double dx, double dy) const {
  const Model& md = *model_;
  const double a = md.edits.albedo(c, m), s = md.edits.range(c, m), ex = dx / s, ey = dy / s;
  if (std::fabs(ex) > R_ + 0.5 || std::fabs(ey) > R_ + 0.5) return 0;
  int k;
  double u;
  knot_interval(md.knots(), std::sqrt(ex * ex + ey * ey), &k, &u);
  const int S = md.knot_count(), T = kind_ == MaterialKind::Ours ? md.terms() : 0;
  if (T == 0) {
    const double g = (1 - u) * mean[k * 3 + c] + u * mean[(k + 1) * 3 + c];
    return a / (s * s) * (kind_ == MaterialKind::SubEdit ? g * g : std::max(0.0, g));
  }
  // mean G_j(r) times mean f_j . h at the exit, h bilinear (eq. 3 over the node's members).
  const Factors& fac = md.factors(c);
  const double fh = at_exit(m, ex, ey, [&](int j) {  // mean f . h_exit
    double v = 0;
    for (int t = 0; t < T; ++t) v += fac.h(t, j) * mean[(S + t) * 3 + c];
    return v;
  });
  return a / (s * s) * std::max(0.0, (1 - u) * mean[k * 3 + c] + u * mean[(k + 1) * 3 + c]) * fh;
}

std::array<double, 3> MaterialEval::pair_node(const double* mean, int ms, double dsx, double dsy, int mo, double dqx,
                                              double dqy) const {
  std::array<double, 3> r{};
  for (int c = 0; c < kChannels; ++c) {
    // The query side is the query's own profile at the node's position (integrate.cl node_pair_rd).
    const double ps = node_source(c, mean, ms, dsx, dsy), pq = profile(c, mo, dqx, dqy);
    r[c] = std::sqrt(std::max(0.0, ps) * std::max(0.0, pq));  // eq. 3
  }
  return r;
}

std::size_t MaterialTables::bytes() const {
  return sizeof(float) * (knots.size() + iso.size() + F.size() + Ht.size() + edits.size() + window.size());
}

MaterialTables pack_material(const RenderMaterial& mat) {
  const MaterialGeometry g = checked_geometry(mat);
  MaterialTables t;
  const int N = g.width * g.height;
  int S = 2, T = 0;
  bool edited = false;
  // Channels R, G, B share a float4 (the fourth lane 0), so the kernel evaluates a profile for all
  // three at once.
  auto put = [](std::vector<float>& v, std::size_t at, int c, float x) { v[at * 4 + std::size_t(c)] = x; };
  if (mat.sample) {
    t.kind = MaterialKind::Measured;
    const Sample& s = *mat.sample;
    const int K = s.window_size();
    t.window.assign(std::size_t(N) * K * 4, 0.0f);
    for (int c = 0; c < kChannels; ++c)
      for (int i = 0; i < N; ++i)
        for (int k = 0; k < K; ++k) put(t.window, std::size_t(i) * K + k, c, s.at(c, i, k));
    t.knots = {0.0f, 1.0f};
  } else {
    const Model& md = *mat.model;
    t.kind = md.kind() == ModelKind::SubEdit ? MaterialKind::SubEdit : MaterialKind::Ours;
    S = md.knot_count();
    t.knots = md.knots().radii();
    t.iso.assign(std::size_t(N) * S * 4, 0.0f);
    for (int c = 0; c < kChannels; ++c)
      for (int i = 0; i < N; ++i)
        for (int k = 0; k < S; ++k) {
          const float v = md.iso(c, i)[k];  // SubEdit interpolates sqrt P (model.hpp)
          put(t.iso, std::size_t(i) * S + k, c, t.kind == MaterialKind::SubEdit ? std::sqrt(std::max(0.0f, v)) : v);
        }
    T = t.kind == MaterialKind::Ours ? md.terms() : 0;
    if (T > 0) {
      t.F.assign(std::size_t(N) * T * 4, 0.0f);
      t.Ht.assign(std::size_t(N) * T * 4, 0.0f);
      for (int c = 0; c < kChannels; ++c) {
        const Factors& f = md.factors(c);
        for (int i = 0; i < N; ++i)
          for (int k = 0; k < T; ++k) {
            put(t.F, std::size_t(i) * T + k, c, f.f(i, k));
            put(t.Ht, std::size_t(i) * T + k, c, f.h(k, i));
          }
      }
    }
    edited = !md.edits.identity();
    if (edited) {
      t.edits.assign(std::size_t(N) * 8, 0.0f);
      for (int i = 0; i < N; ++i)
        for (int c = 0; c < kChannels; ++c) {
          t.edits[std::size_t(i) * 8 + c] = md.edits.albedo(c, i);
          t.edits[std::size_t(i) * 8 + 4 + c] = 1.0f / md.edits.range(c, i);
        }
    }
  }
  t.defines = "-DKIND=" + std::to_string(int(t.kind)) + " -DW=" + std::to_string(g.width) +
              " -DH=" + std::to_string(g.height) + " -DR=" + std::to_string(g.radius) + " -DS=" + std::to_string(S) +
              " -DT=" + std::to_string(T) + " -DEDITED=" + std::to_string(edited ? 1 : 0);
  return t;
}

}  // namespace lucent::render
