// Double-precision CPU references of kernels/nmf.cl: the same formulas, written entry by entry
// in plain C++ for clarity rather than speed. Tests compare every kernel against them.
#include <cmath>
#include <vector>

#include "fit/nmf_solver.hpp"

namespace lucent::fit {

namespace {
constexpr double kEps = 1e-16;   // §III-C
constexpr double kTiny = 1e-30;  // as NMF_TINY in the kernel

// Calls fn(x, y, k, xo, yo, e) for every window entry whose exit lies inside the sample.
template <class Fn>
void for_each_entry(const NmfLayout& lay, Fn&& fn) {
  const Window win = lay.window();
  for (int y = 0; y < lay.H; ++y)
    for (int x = 0; x < lay.W; ++x)
      for (int k = 0; k < win.size(); ++k) {
        const int xo = x + win.dx(k), yo = y + win.dy(k);
        if (xo < 0 || yo < 0 || xo >= lay.W || yo >= lay.H) continue;
        fn(x, y, k, xo, yo, lay.entry(x, y, k));
      }
}

double fh_at(const NmfLayout& lay, const std::vector<float>& F, const std::vector<float>& H, int x, int y, int xo,
             int yo) {
  double s = 0;
  for (int t = 0; t < lay.T; ++t) s += double(F[lay.factor(t, x, y)]) * H[lay.factor(t, xo, yo)];
  return s;
}

double kl_term(double w, double q, double fh) {
  const double ratio = q / (fh + kEps);
  return w * (fh - q + q * std::log(std::max(ratio, kTiny)));
}

// x <- x * num / den where den > 0 (a term without weight keeps its value).
std::vector<double> apply(const std::vector<float>& X, const std::vector<double>& num, const std::vector<double>& den) {
  std::vector<double> out(X.begin(), X.end());
  for (std::size_t n = 0; n < out.size(); ++n)
    if (den[n] > 0) out[n] = X[n] * num[n] / den[n];
  return out;
}
}  // namespace

double reference_objective(const NmfLayout& lay, const std::vector<float>& q, const std::vector<float>& w,
                           const std::vector<float>& F, const std::vector<float>& H, std::vector<double>* fh) {
  if (fh) fh->assign(lay.entry_floats(), 0.0);
  double d = 0;
  for_each_entry(lay, [&](int x, int y, int, int xo, int yo, std::size_t e) {
    const double v = fh_at(lay, F, H, x, y, xo, yo);
    d += kl_term(w[e], q[e], v);
    if (fh && w[e] > 0) (*fh)[e] = v;
  });
  return d;
}

std::vector<double> reference_update_h(const NmfLayout& lay, const std::vector<float>& q, const std::vector<float>& w,
                                       const std::vector<float>& F, const std::vector<float>& H) {
  std::vector<double> num(H.size(), 0.0), den(H.size(), 0.0);
  for_each_entry(lay, [&](int x, int y, int, int xo, int yo, std::size_t e) {
    const double r = w[e] * q[e] / (fh_at(lay, F, H, x, y, xo, yo) + kEps);
    for (int t = 0; t < lay.T; ++t) {
      const std::size_t j = lay.factor(t, xo, yo);
      num[j] += r * F[lay.factor(t, x, y)];
      den[j] += double(w[e]) * F[lay.factor(t, x, y)];
    }
  });
  return apply(H, num, den);
}

std::vector<double> reference_update_f(const NmfLayout& lay, const std::vector<float>& q, const std::vector<float>& w,
                                       const std::vector<float>& F, const std::vector<float>& H, double* objective) {
  std::vector<double> num(F.size(), 0.0), den(F.size(), 0.0);
  double d = 0;
  for_each_entry(lay, [&](int x, int y, int, int xo, int yo, std::size_t e) {
    const double v = fh_at(lay, F, H, x, y, xo, yo);
    d += kl_term(w[e], q[e], v);
    const double r = w[e] * q[e] / (v + kEps);
    for (int t = 0; t < lay.T; ++t) {
      const std::size_t i = lay.factor(t, x, y);
      num[i] += r * H[lay.factor(t, xo, yo)];
      den[i] += double(w[e]) * H[lay.factor(t, xo, yo)];
    }
  });
  if (objective) *objective = d;
  return apply(F, num, den);
}

}  // namespace lucent::fit
