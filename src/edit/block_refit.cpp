// The "refit" method of the light-blocking stroke: F and H of the points near the stroke are
// refitted, at the model's T, to the blocked target Q'(i, o) = f_i . h_o tau(i, o) (tau from the
// band geometry, edit/stroke.hpp) by alternating non-negative least squares on the relative change
// of every window pair, every other point fixed. Compact (T unchanged) but approximate: near the
// stroke each side has about half the terms to itself (docs/editing.md "Block").
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>

#include "edit/editor_impl.hpp"
#include "edit/parallel.hpp"
#include "edit/stroke.hpp"
#include "lucent/error.hpp"

namespace lucent::edit {

namespace {

// Relative weights of the pair classes: crossing pairs only need to drop to 1 - s (the fit
// over-achieves at full weight), pairs grazing the band (within 2 pixels, the brush footprint)
// are the hardest to fit and the least constrained by the criterion.
constexpr double kCrossWeight = 0.5, kGrazeWeight = 0.1;

// argmin_{x >= 0} x^T G x - 2 b^T x by projected Gauss-Seidel, warm-started at x.
void nn_solve(const std::vector<double>& G, const std::vector<double>& b, int T, std::vector<double>& x,
              std::vector<double>& gx) {
  double trace = 0;
  for (int t = 0; t < T; ++t) trace += G[std::size_t(t) * T + t];
  const double ridge = 1e-10 * (trace / T) + 1e-300;
  for (int t = 0; t < T; ++t) {
    double s = 0;
    for (int u = 0; u < T; ++u) s += G[std::size_t(t) * T + u] * x[std::size_t(u)];
    gx[std::size_t(t)] = s;
  }
  for (int it = 0; it < 60; ++it) {
    double change = 0, scale = 0;
    for (int t = 0; t < T; ++t) {
      const double d = G[std::size_t(t) * T + t] + ridge;
      const double nx = std::max(0.0, x[std::size_t(t)] - (gx[std::size_t(t)] - b[std::size_t(t)]) / d);
      const double delta = nx - x[std::size_t(t)];
      if (delta != 0) {
        for (int u = 0; u < T; ++u) gx[std::size_t(u)] += delta * G[std::size_t(u) * T + t];
        x[std::size_t(t)] = nx;
      }
      change = std::max(change, std::fabs(delta));
      scale = std::max(scale, nx);
    }
    if (change <= 1e-7 * scale) break;
  }
}

struct Region {
  std::vector<int> points;                              // Omega: refitted points
  std::vector<std::vector<std::pair<int, float>>> cut;  // per Omega point: (k, 1 - tau) of its blocked pairs
  std::vector<std::vector<int>> graze;                  // per Omega point: k of pairs passing near the band
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;                 // box of Omega dilated by R, clipped
};

Region make_region(const Model& m, const Stroke& st, double strength, const Selection& sel) {
  const int W = m.width(), H = m.height(), R = m.radius();
  const Window win = m.window();
  const double reach = R * std::sqrt(2.0) + 0.5 * st.width() + 1e-9;
  Region g;
  for (int i = 0; i < m.points(); ++i)
    if (sel.at(i) > 0 && st.distance({double(i % W), double(i / W)}) <= reach) g.points.push_back(i);
  g.cut.resize(g.points.size());
  g.graze.resize(g.points.size());
  if (g.points.empty()) return g;
  g.x0 = W, g.y0 = H;
  parallel_for(static_cast<int>(g.points.size()), 0, [&](int b, int e) {
    for (int n = b; n < e; ++n) {
      const int i = g.points[std::size_t(n)], x = i % W, y = i / W;
      const PixelPoint p{double(x), double(y)};
      for (int k = 0; k < win.size(); ++k) {
        const int xo = x + win.dx(k), yo = y + win.dy(k);
        if (xo < 0 || yo < 0 || xo >= W || yo >= H) continue;
        const double w = std::min(sel.at(i), sel.at(yo * W + xo));
        if (!(w > 0)) continue;
        const double blocked = strength * w * (1.0 - st.open_share(p, {double(xo), double(yo)}));
        if (blocked > 0)
          g.cut[std::size_t(n)].emplace_back(k, static_cast<float>(blocked));
        else if (st.segment_distance(p, {double(xo), double(yo)}) < 2.0 + 0.5 * st.width())
          g.graze[std::size_t(n)].push_back(k);
      }
    }
  });
  for (int i : g.points) {
    g.x0 = std::min(g.x0, i % W);
    g.x1 = std::max(g.x1, i % W);
    g.y0 = std::min(g.y0, i / W);
    g.y1 = std::max(g.y1, i / W);
  }
  g.x0 = std::max(0, g.x0 - R);
  g.y0 = std::max(0, g.y0 - R);
  g.x1 = std::min(W - 1, g.x1 + R);
  g.y1 = std::min(H - 1, g.y1 + R);
  return g;
}

// Per Omega point and window entry k, the target and weight of the two pairs it is refitted on:
// as entry point (F step: pair (p, p + d_k)) and as exit point (H step: pair (p + d_k, p)).
// Target Q*(i, o) = f0_i . h0_o (1 - cut); weight 1 / max(Q0, floor)^2, so the fit minimises the
// relative change of every pair; times 0.01 for pairs that carry little light (G below 1e-3 of the
// centre value, where the original fit was loosely constrained), 0 below 1e-4.
struct PairTable {
  std::vector<float> tf, wf, th, wh;  // [n][k]
};

PairTable make_pairs(const Model& m, const Region& g, int c, const std::vector<float>& F0,
                     const std::vector<float>& Ht0) {
  const int W = m.width(), H = m.height(), T = m.terms(), K = m.window().size();
  const Window win = m.window();
  std::vector<RadialKnots::Hat> hats(static_cast<std::size_t>(K));
  for (int k = 0; k < K; ++k) hats[std::size_t(k)] = m.knots().hat(std::hypot(double(win.dx(k)), double(win.dy(k))));
  auto G = [&](int i, int k) {
    const float* v = m.iso(c, i);
    const RadialKnots::Hat& h = hats[std::size_t(k)];
    return std::max(0.0, double(h.w0) * v[h.s] + double(h.w1) * v[h.s + 1]);
  };
  const int centre = win.index(0, 0);
  PairTable pt;
  const std::size_t n_all = g.points.size() * std::size_t(K);
  pt.tf.assign(n_all, 0.0f);
  pt.wf.assign(n_all, 0.0f);
  pt.th.assign(n_all, 0.0f);
  pt.wh.assign(n_all, 0.0f);
  parallel_for(static_cast<int>(g.points.size()), 0, [&](int b, int e) {
    std::vector<float> cut(static_cast<std::size_t>(K));
    for (int n = b; n < e; ++n) {
      const int p = g.points[std::size_t(n)], x = p % W, y = p / W;
      std::fill(cut.begin(), cut.end(), 0.0f);
      std::vector<float> cls(static_cast<std::size_t>(K), 1.0f);
      for (const auto& [k, v] : g.cut[std::size_t(n)])
        cut[std::size_t(k)] = v, cls[std::size_t(k)] = float(kCrossWeight);
      for (int k : g.graze[std::size_t(n)]) cls[std::size_t(k)] = float(kGrazeWeight);
      const float* fp = F0.data() + std::size_t(p) * T;
      const float* hp = Ht0.data() + std::size_t(p) * T;
      double mean = 0;
      int count = 0;
      std::vector<double> qf(static_cast<std::size_t>(K), -1.0), qh(static_cast<std::size_t>(K), -1.0);
      for (int k = 0; k < K; ++k) {
        const int xo = x + win.dx(k), yo = y + win.dy(k);
        if (xo < 0 || yo < 0 || xo >= W || yo >= H) continue;
        const int o = yo * W + xo;
        double a = 0, bb = 0;
        for (int t = 0; t < T; ++t) {
          a += double(fp[t]) * Ht0[std::size_t(o) * T + t];  // Q0(p, o)
          bb += double(F0[std::size_t(o) * T + t]) * hp[t];  // Q0(o, p)
        }
        qf[std::size_t(k)] = a;
        qh[std::size_t(k)] = bb;
        mean += a + bb;
        count += 2;
      }
      const double floor = 0.05 * (count ? mean / count : 1.0) + 1e-30;
      const double g0 = G(p, centre);
      for (int k = 0; k < K; ++k) {
        if (qf[std::size_t(k)] < 0) continue;
        const int o = (y + win.dy(k)) * W + x + win.dx(k);
        const double gg = std::sqrt(G(p, k) * G(o, k) / std::max(g0 * G(o, centre), 1e-300));
        if (gg < 1e-4) continue;  // no light: left out of the fit
        const double sig = (gg >= 1e-3 ? 1.0 : 0.01) * cls[std::size_t(k)];
        const std::size_t at = std::size_t(n) * K + k;
        const double keep = 1.0 - cut[std::size_t(k)];
        pt.tf[at] = static_cast<float>(qf[std::size_t(k)] * keep);
        pt.th[at] = static_cast<float>(qh[std::size_t(k)] * keep);
        pt.wf[at] = static_cast<float>(sig / std::pow(std::max(qf[std::size_t(k)], floor), 2));
        pt.wh[at] = static_cast<float>(sig / std::pow(std::max(qh[std::size_t(k)], floor), 2));
      }
    }
  });
  return pt;
}

// One half step: for every Omega point p, x_p = argmin_{x >= 0} sum_k w_k (x . y_{p+d_k} - t_k)^2
// with the other factor's vectors y fixed (`rows`), targets and weights from the pair table. The
// normal equations come from one GEMM per point (Y^T Y of the weighted rows).
template <class Y, class Out>
void half_step(const Model& m, const Region& g, int T, int threads, const std::vector<float>& tgt,
               const std::vector<float>& wgt, Y rows, Out out) {
  const int W = m.width(), K = m.window().size();
  const Window win = m.window();
  parallel_for(static_cast<int>(g.points.size()), threads, [&](int b, int e) {
    Eigen::MatrixXf Yw(K, T);
    Eigen::VectorXf tw(K);
    std::vector<double> G(static_cast<std::size_t>(T) * T), rhs(static_cast<std::size_t>(T)),
        x(static_cast<std::size_t>(T)), gx(static_cast<std::size_t>(T));
    for (int n = b; n < e; ++n) {
      const int p = g.points[std::size_t(n)], px = p % W, py = p / W;
      int rowsn = 0;
      for (int k = 0; k < K; ++k) {
        const std::size_t at = std::size_t(n) * K + k;
        if (!(wgt[at] > 0)) continue;
        const float sw = std::sqrt(wgt[at]);
        const float* y = rows((py + win.dy(k)) * W + px + win.dx(k));
        for (int t = 0; t < T; ++t) Yw(rowsn, t) = sw * y[t];
        tw(rowsn) = sw * tgt[at];
        ++rowsn;
      }
      const auto Yv = Yw.topRows(rowsn);
      const Eigen::MatrixXf Gf = Yv.transpose() * Yv;
      const Eigen::VectorXf bf = Yv.transpose() * tw.head(rowsn);
      for (int t = 0; t < T; ++t) {
        rhs[std::size_t(t)] = bf(t);
        for (int u = 0; u < T; ++u) G[std::size_t(t) * T + u] = Gf(t, u);
      }
      float* o = out(p);
      for (int t = 0; t < T; ++t) x[std::size_t(t)] = o[t];
      nn_solve(G, rhs, T, x, gx);
      for (int t = 0; t < T; ++t) o[t] = static_cast<float>(x[std::size_t(t)]);
    }
  });
}

void refit_channel(const Model& m, const Region& g, int c, Factors& f, int sweeps, int threads) {
  const int T = f.T, N = f.N;
  const std::vector<float> F0 = f.F;
  // H point-major (a column of H is one vector), current and original.
  std::vector<float> Ht(std::size_t(N) * T);
  for (int t = 0; t < T; ++t)
    for (int j = 0; j < N; ++j) Ht[std::size_t(j) * T + t] = f.h(t, j);
  const std::vector<float> Ht0 = Ht;
  const PairTable pt = make_pairs(m, g, c, F0, Ht0);
  auto frow = [&](int i) { return f.F.data() + std::size_t(i) * T; };
  auto hrow = [&](int j) { return Ht.data() + std::size_t(j) * T; };
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    half_step(m, g, T, threads, pt.tf, pt.wf, hrow, frow);  // F step: pairs (i, i + d_k), H fixed
    half_step(m, g, T, threads, pt.th, pt.wh, frow, hrow);  // H step: pairs (j + d_k, j), F fixed
  }
  for (int t = 0; t < T; ++t)
    for (int j : g.points) f.h(t, j) = Ht[std::size_t(j) * T + t];
}

}  // namespace

EditReport block_refit(Session& s, const StrokeEdit& e, const Selection& sel) {
  const Stroke st(e.points, e.width);
  EditReport r;
  r.op = "block";
  if (e.sweeps == 0) return r;
  const Region g = make_region(s.m, st, e.strength, sel);
  r.selected = g.points.size();
  if (g.points.empty()) {
    r.warnings.push_back("the stroke is farther than a window from every selected point: nothing to block");
    return r;
  }
  for (int c = 0; c < kChannels; ++c) refit_channel(s.m, g, c, s.m.factors(c), e.sweeps, s.threads());
  // F rows and H columns of the region changed: every point with a region point in its window.
  // The albedo drops by the blocked share: block absorbs, it is not renormalised.
  s.refresh_points(s.dilate(g.points));
  return r;
}

}  // namespace lucent::edit
