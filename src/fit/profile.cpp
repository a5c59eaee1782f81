// Symmetrisation, 2-D profiles, the isotropic NNLS fit and the NMF target/weights (paper §III-C,
// DESIGN §1.2 steps 1-4). Loops run window offset k outermost so the entry planes stream.
#include "fit/profile.hpp"

#include <algorithm>
#include <cmath>

#include "fit/nnls.hpp"

namespace lucent::fit {

namespace {
// Calls fn(x, y, e) for every point whose exit x + d_k lies in the sample; e = lay.entry(x, y, k).
template <class Fn>
void for_valid_points(const NmfLayout& lay, int k, Fn&& fn) {
  const Window win = lay.window();
  const int dx = win.dx(k), dy = win.dy(k);
  const int x0 = std::max(0, -dx), x1 = std::min(lay.W, lay.W - dx);
  const int y0 = std::max(0, -dy), y1 = std::min(lay.H, lay.H - dy);
  for (int y = y0; y < y1; ++y) {
    const std::size_t row = lay.entry(0, y, k);
    for (int x = x0; x < x1; ++x) fn(x, y, row + x);
  }
}

float peak(const float* v, int S) { return *std::max_element(v, v + S); }
}  // namespace

std::vector<RadialKnots::Hat> window_hats(const Window& win, const RadialKnots& knots) {
  std::vector<RadialKnots::Hat> h(win.size());
  for (int k = 0; k < win.size(); ++k) h[k] = knots.hat(std::hypot(double(win.dx(k)), double(win.dy(k))));
  return h;
}

std::vector<float> symmetric_profiles(const Sample& sample, int c, const NmfLayout& lay) {
  std::vector<float> P(lay.entry_floats(), 0.0f);
  const Window win = sample.window();
  const float* rd = sample.channel(c);
  const std::size_t K = win.size();
  for (int k = 0; k < win.size(); ++k) {
    const int mk = win.mirror(k);
    const std::ptrdiff_t shift = std::ptrdiff_t(win.dy(k)) * sample.width() + win.dx(k);
    for_valid_points(lay, k, [&](int x, int y, std::size_t e) {
      const std::size_t i = std::size_t(sample.point(x, y));
      const std::size_t o = std::size_t(std::ptrdiff_t(i) + shift);
      P[e] = 0.5f * (rd[i * K + k] + rd[o * K + mk]);  // step 1: R_s = (R_d(xi,xo) + R_d(xo,xi)) / 2
    });
  }
  return P;
}

std::vector<float> fit_isotropic(const NmfLayout& lay, const std::vector<float>& P, const RadialKnots& knots) {
  const int S = knots.size(), N = lay.W * lay.H;
  const auto hats = window_hats(lay.window(), knots);
  // Normal equations of the hat basis are tridiagonal: diagonal, first off-diagonal, right side.
  std::vector<double> diag(std::size_t(N) * S, 0.0), off(std::size_t(N) * S, 0.0), rhs(std::size_t(N) * S, 0.0);
  for (int k = 0; k < lay.K(); ++k) {
    const RadialKnots::Hat h = hats[k];
    if (h.w0 == 0 && h.w1 == 0) continue;
    for_valid_points(lay, k, [&](int x, int y, std::size_t e) {
      const std::size_t b = (std::size_t(y) * lay.W + x) * S + h.s;
      const double p = P[e];
      diag[b] += double(h.w0) * h.w0;
      diag[b + 1] += double(h.w1) * h.w1;
      off[b] += double(h.w0) * h.w1;
      rhs[b] += h.w0 * p;
      rhs[b + 1] += h.w1 * p;
    });
  }
  std::vector<float> iso(std::size_t(N) * S);
  Eigen::MatrixXd M(S, S);
  Eigen::VectorXd r(S);
  for (int i = 0; i < N; ++i) {
    const std::size_t b = std::size_t(i) * S;
    M.setZero();
    for (int s = 0; s < S; ++s) {
      M(s, s) = diag[b + s];
      r(s) = rhs[b + s];
      if (s + 1 < S) M(s, s + 1) = M(s + 1, s) = off[b + s];
    }
    const Eigen::VectorXd g = nnls_normal(M, r);
    for (int s = 0; s < S; ++s) iso[b + s] = static_cast<float>(g(s));
  }
  return iso;
}

std::vector<float> nmf_weights(const NmfLayout& lay, const RadialKnots& knots, const std::vector<float>& iso,
                               NmfLoss loss) {
  const int S = knots.size();
  const auto hats = window_hats(lay.window(), knots);
  std::vector<float> w(lay.entry_floats(), 0.0f);
  for (int k = 0; k < lay.K(); ++k)
    for_valid_points(lay, k, [&](int x, int y, std::size_t e) {
      const float* v = iso.data() + (std::size_t(y) * lay.W + x) * S;
      const double g = iso_at(v, hats[k]);
      if (OmegaTest::inside(g, peak(v, S))) w[e] = loss == NmfLoss::GKL ? static_cast<float>(g) : 1.0f;
    });
  return w;
}

void nmf_target_in_place(const NmfLayout& lay, const RadialKnots& knots, const std::vector<float>& iso,
                         double c_sparse, std::vector<float>& P) {
  constexpr double kEps = 1e-16;  // §III-C: max(P - c_sparse, eps)
  const int S = knots.size();
  const auto hats = window_hats(lay.window(), knots);
  for (int k = 0; k < lay.K(); ++k)
    for_valid_points(lay, k, [&](int x, int y, std::size_t e) {
      const float* v = iso.data() + (std::size_t(y) * lay.W + x) * S;
      const double g = iso_at(v, hats[k]);
      // c_sparse acts on the residual Q = P / G, which is dimensionless (see FitOptions::sparsity).
      P[e] = OmegaTest::inside(g, peak(v, S)) ? static_cast<float>(std::max(P[e] / g - c_sparse, kEps)) : 0.0f;
    });
}

}  // namespace lucent::fit
