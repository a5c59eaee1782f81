// The steps before the factorisation (paper §III-C, DESIGN §1.2 steps 1-3): symmetrised 2-D
// profiles P_x(d) = R_s(x, x+d), the isotropic term by NNLS on radial knots, and the NMF target
// and weights built from them. Everything is per channel, in the NmfLayout entry planes.
#pragma once
#include <vector>

#include "fit/nmf_layout.hpp"
#include "lucent/fit.hpp"
#include "lucent/model.hpp"
#include "lucent/sample.hpp"

namespace lucent::fit {

/// Hat weights of every window offset k at r = |d_k| (the same for every point).
std::vector<RadialKnots::Hat> window_hats(const Window& win, const RadialKnots& knots);

/// P_x(d) = R_s(x, x+d) with R_s(xi, xo) = (R_d(xi, xo) + R_d(xo, xi)) / 2 (both are valid whenever
/// xo is in the sample, the window being symmetric), in the entry planes of `lay`; 0 elsewhere.
std::vector<float> symmetric_profiles(const Sample& sample, int c, const NmfLayout& lay);

/// Knot values of the isotropic term of every point, [i][s]: the non-negative least-squares fit of
/// the piecewise-linear radial function G(x, x+d) = P_x(|d|) to P_x(d) over the valid window.
std::vector<float> fit_isotropic(const NmfLayout& lay, const std::vector<float>& P, const RadialKnots& knots);

/// G(x, x+d) from the knot values `iso` ([i][s]) at entry (x, y, k).
inline double iso_at(const float* iso_point, const RadialKnots::Hat& h) {
  return double(h.w0) * iso_point[h.s] + double(h.w1) * iso_point[h.s + 1];
}

/// Whether entry (x, y, k) belongs to the NMF mask Omega: its exit is in the sample and G there is
/// a meaningful fraction of the point's peak (where G vanishes, P / G is undefined and eq. 3 gives 0).
struct OmegaTest {
  static constexpr double kRelativeFloor = 1e-9;
  static bool inside(double g, double g_peak) { return g > kRelativeFloor * g_peak && g > 0; }
};

/// NMF weights w on Omega: G for NmfLoss::GKL, 1 for NmfLoss::Residual; 0 off Omega.
std::vector<float> nmf_weights(const NmfLayout& lay, const RadialKnots& knots, const std::vector<float>& iso,
                               NmfLoss loss);
/// Turns P into the NMF target q = max(P / G - c_sparse, eps) on Omega (0 off it), in place.
void nmf_target_in_place(const NmfLayout& lay, const RadialKnots& knots, const std::vector<float>& iso,
                         double c_sparse, std::vector<float>& P);

}  // namespace lucent::fit
