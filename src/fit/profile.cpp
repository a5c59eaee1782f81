// Symmetrisation, 2-D profiles, the isotropic NNLS fit and the NMF target/weights (paper §III-C,
// DESIGN §1.2 steps 1-4). Loops run window offset k outermost so the entry planes stream.
#include "fit/profile.hpp"

#include <algorithm>
#include <cmath>

#include "fit/nnls.hpp"

namespace lucent::fit {

namespace {
float peak(const float* v, int S) {
  return *std::max_element(v, v + S);
}
}  // namespace

std::vector<RadialKnots::Hat> window_hats(const Window& win, const RadialKnots& knots) {
  std::vector<RadialKnots::Hat> h(win.size());
  for (int k = 0; k < win.size(); ++k) h[k] = knots.hat(std::hypot(double(win.dx(k)), double(win.dy(k))));
  return h;
}

std::vector<float> symmetric_profiles(const Sample& sample, int c, const NmfLayout& lay) {
  std::vector<float> P(lay.entry_floats(), kNoEntry);
  const Window win = sample.window();
  const float* rd = sample.channel(c);
  const std::size_t K = win.size();
  for_each_valid_entry(lay, [&](int x, int y, int k, std::size_t e) {
    const std::size_t i = std::size_t(sample.point(x, y));
    const std::size_t o = std::size_t(sample.point(x + win.dx(k), y + win.dy(k)));
    // Step 1: R_s = (R_d(xi,xo) + R_d(xo,xi)) / 2; float + is commutative, so P stays symmetric.
    P[e] = std::max(0.0f, 0.5f * (rd[i * K + k] + rd[o * K + win.mirror(k)]));
  });
  return P;
}

std::vector<float> fit_isotropic(const NmfLayout& lay, const std::vector<float>& P, const RadialKnots& knots) {
  const int S = knots.size(), N = lay.W * lay.H;
  const auto hats = window_hats(lay.window(), knots);
  // Normal equations of the hat basis are tridiagonal: diagonal, first off-diagonal, right side.
  std::vector<double> diag(std::size_t(N) * S, 0.0), off(std::size_t(N) * S, 0.0), rhs(std::size_t(N) * S, 0.0);
  for_each_valid_entry(lay, [&](int x, int y, int k, std::size_t e) {
    const RadialKnots::Hat h = hats[k];
    const std::size_t b = (std::size_t(y) * lay.W + x) * S + h.s;
    const double p = P[e];
    diag[b] += double(h.w0) * h.w0;
    diag[b + 1] += double(h.w1) * h.w1;
    off[b] += double(h.w0) * h.w1;
    rhs[b] += h.w0 * p;
    rhs[b + 1] += h.w1 * p;
  });
  std::vector<float> iso(std::size_t(N) * S);
  TridiagonalNnls nnls;
  std::vector<double> g(static_cast<std::size_t>(S));
  for (int i = 0; i < N; ++i) {
    const std::size_t b = std::size_t(i) * S;
    nnls.solve(S, diag.data() + b, off.data() + b, rhs.data() + b, g.data());
    for (int s = 0; s < S; ++s) iso[b + s] = static_cast<float>(g[s]);
  }
  return iso;
}

void clean_knots(std::vector<float>& iso, int S) {
  for (std::size_t b = 0; b + S <= iso.size(); b += S) {
    const float floor = static_cast<float>(kKnotFloor * peak(iso.data() + b, S));
    for (int s = 0; s < S; ++s)
      if (iso[b + s] <= floor) iso[b + s] = 0.0f;
  }
}

void finish_fit(Model& m, const Sample& sample, std::chrono::steady_clock::time_point start, bool compute_errors,
                const ProgressFn& progress) {
  m.fit.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (compute_errors) m.fit.errors = evaluate(sample, m);
  if (progress) progress(1.0, "done");
}

}  // namespace lucent::fit
