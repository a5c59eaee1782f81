// Double-precision CPU references of kernels/nmf.cl: the same formulas, written entry by entry
// in plain C++ for clarity rather than speed. Tests compare every kernel against them.
#include <cmath>
#include <vector>

#include "fit/nmf_solver.hpp"

namespace lucent::fit {

namespace {
constexpr double kEps = 1e-16;   // §III-C
constexpr double kTiny = 1e-30;  // as NMF_TINY in the kernel

// Calls fn(x, y, k, xo, yo, e, q, w) for every window entry in Omega (exit in the sample, G > 0),
// with the target and weight of nmf_target().
template <class Fn>
void for_each_entry(const NmfLayout& lay, const NmfData& d, Fn&& fn) {
  const Window win = lay.window();
  const int S = d.knots.size();
  std::vector<RadialKnots::Hat> hats(win.size());
  for (int k = 0; k < win.size(); ++k) hats[k] = d.knots.hat(std::hypot(double(win.dx(k)), double(win.dy(k))));
  for_each_valid_entry(lay, [&](int x, int y, int k, std::size_t e) {
    const float* v = d.iso->data() + (std::size_t(y) * lay.W + x) * S;
    const RadialKnots::Hat& h = hats[k];
    const double g = double(h.w0) * v[h.s] + double(h.w1) * v[h.s + 1];
    double q = 0, w = 0;
    nmf_target((*d.P)[e], g, d.c_sparse, d.loss, q, w);
    if (w > 0) fn(x, y, k, x + win.dx(k), y + win.dy(k), e, q, w);
  });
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

// x <- x (num / den)^omega where den > 0 (a term without weight keeps its value).
std::vector<double> apply(const std::vector<float>& X, const std::vector<double>& num, const std::vector<double>& den,
                          double omega) {
  std::vector<double> out(X.begin(), X.end());
  for (std::size_t n = 0; n < out.size(); ++n)
    if (den[n] > 0) out[n] = X[n] * (omega == 1.0 ? num[n] / den[n] : std::pow(num[n] / den[n], omega));
  return out;
}
}  // namespace

double reference_objective(const NmfLayout& lay, const NmfData& data, const std::vector<float>& F,
                           const std::vector<float>& H, std::vector<double>* fh) {
  if (fh) fh->assign(lay.entry_floats(), 0.0);
  double d = 0;
  for_each_entry(lay, data, [&](int x, int y, int, int xo, int yo, std::size_t e, double q, double w) {
    const double v = fh_at(lay, F, H, x, y, xo, yo);
    d += kl_term(w, q, v);
    if (fh) (*fh)[e] = v;
  });
  return d;
}

std::vector<double> reference_update_h(const NmfLayout& lay, const NmfData& data, const std::vector<float>& F,
                                       const std::vector<float>& H, double omega) {
  std::vector<double> num(H.size(), 0.0), den(H.size(), 0.0);
  for_each_entry(lay, data, [&](int x, int y, int, int xo, int yo, std::size_t, double q, double w) {
    const double r = w * q / (fh_at(lay, F, H, x, y, xo, yo) + kEps);
    for (int t = 0; t < lay.T; ++t) {
      const std::size_t j = lay.factor(t, xo, yo);
      num[j] += r * F[lay.factor(t, x, y)];
      den[j] += w * F[lay.factor(t, x, y)];
    }
  });
  return apply(H, num, den, omega);
}

std::vector<double> reference_update_f(const NmfLayout& lay, const NmfData& data, const std::vector<float>& F,
                                       const std::vector<float>& H, double* objective, double omega) {
  std::vector<double> num(F.size(), 0.0), den(F.size(), 0.0);
  double d = 0;
  for_each_entry(lay, data, [&](int x, int y, int, int xo, int yo, std::size_t, double q, double w) {
    const double v = fh_at(lay, F, H, x, y, xo, yo);
    d += kl_term(w, q, v);
    const double r = w * q / (v + kEps);
    for (int t = 0; t < lay.T; ++t) {
      const std::size_t i = lay.factor(t, x, y);
      num[i] += r * H[lay.factor(t, xo, yo)];
      den[i] += w * H[lay.factor(t, xo, yo)];
    }
  });
  if (objective) *objective = d;
  return apply(F, num, den, omega);
}

}  // namespace lucent::fit
