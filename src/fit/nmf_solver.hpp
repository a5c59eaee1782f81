// Host side of the windowed NMF of one channel (kernels/nmf.cl): owns the device buffers of the
// fit target q, the weights w and the padded factors, launches the update kernels and normalises.
// Also the double-precision CPU references of every kernel (nmf_reference.cpp), used by the tests.
#pragma once
#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "cl/runtime.hpp"
#include "fit/nmf_layout.hpp"
#include "lucent/context.hpp"
#include "lucent/fit.hpp"
#include "lucent/model.hpp"

namespace lucent::fit {

/// What the NMF of one channel fits (host arrays, NmfLayout shapes): the symmetrised profile P
/// [i][K8] with -1 off the sample, the isotropic knots [i][S], and how target and weight follow
/// from them (eq. 2): q = max(P / G - c_sparse, eps), w = G (GKL) or 1 (Residual) on Omega.
struct NmfData {
  const std::vector<float>* P = nullptr;
  const std::vector<float>* iso = nullptr;
  RadialKnots knots;
  NmfLoss loss = NmfLoss::GKL;
  double c_sparse = 0;
};

/// Target q and weight w of one entry with profile value p and isotropic value g (0, 0 off Omega).
inline void nmf_target(double p, double g, double c_sparse, NmfLoss loss, double& q, double& w) {
  if (p >= 0 && g > 0) {
    q = std::max(p / g - c_sparse, 1e-16);  // §III-C: max(P - c_sparse, eps), on the residual P / G
    w = loss == NmfLoss::GKL ? g : 1.0;
  } else {
    q = w = 0;
  }
}

/// Device seconds of the launches of one iteration (0 without a profiling context).
struct NmfTiming {
  double update_h = 0, update_f = 0;
};

class NmfSolver {
 public:
  /// Builds the kernels for `layout.T` terms and `knots` radial knots (cached by the runtime).
  NmfSolver(const Context& ctx, const NmfLayout& layout, int knots);

  const NmfLayout& layout() const { return lay_; }

  /// Uploads the profile P (layout.entry_floats(); -1 off the sample). Replaces the previous one.
  void set_profiles(const std::vector<float>& P);
  /// Uploads the isotropic knots (points x S) with the hat weights of their radii (the F update
  /// forms G from them) and G(x, x+d) exit-major for the H update.
  void set_isotropic(const std::vector<float>& iso, const RadialKnots& knots);
  void set_loss(NmfLoss loss, double c_sparse);
  /// Exponent of the multiplicative step, X <- X (num / den)^omega: 1 is the plain MU (monotone);
  /// up to ~2 converges faster but without the guarantee (the fit driver checks D).
  void set_overrelaxation(double omega) { omega_ = static_cast<float>(omega); }
  void set_data(const NmfData& d) {
    set_profiles(*d.P);
    set_isotropic(*d.iso, d.knots);
    set_loss(d.loss, d.c_sparse);
  }
  /// Uploads padded F and H (each layout.factor_floats(); the padding must be 0).
  void set_factors(const std::vector<float>& F, const std::vector<float>& H);
  void get_factors(std::vector<float>& F, std::vector<float>& H);

  /// D(F, H) = sum_Omega w (FH - q + q log(q / FH)) of the current factors.
  double objective();
  /// One multiplicative iteration: H update, then F update. With `with_objective` returns
  /// D(F_old, H_new), the objective between the two half steps (non-increasing from iteration to
  /// iteration, like D itself); without it (saves the log of every entry) returns NaN.
  double iterate(bool with_objective = true, NmfTiming* timing = nullptr);
  /// Rescales every column of F to mean 1 over the sample's points and the matching row of H by
  /// the inverse, so FH (and D) is unchanged while F and H stay well scaled.
  void normalize();
  /// FH on Omega in the entry layout (0 where w == 0); returns the objective as well.
  double reconstruct(std::vector<float>& fh);

  /// Floating-point operations of one iterate() as counted for GFLOP/s: per valid entry 2T for
  /// FH plus 4T for the numerator and denominator sums, in each of the two updates.
  static double flops_per_iteration(std::size_t valid_entries, int T) { return 12.0 * T * double(valid_entries); }

 private:
  double run_objective(bool write_fh);
  double sum_partials(std::size_t groups);
  /// Sets the COMMON_ARGS of kernels/nmf.cl (arguments 0..14); `exit_major` takes G from Gt.
  void set_common(cl::Kernel& k, bool exit_major) const;

  cl::Runtime& rt_;
  NmfLayout lay_;
  cl::Kernel k_obj_, k_h_, k_f_;
  int S_;
  NmfLoss loss_ = NmfLoss::GKL;
  float c_sparse_ = 0;
  float omega_ = 1;
  cl::Buffer P_, Gt_, iso_, hat_, F_, H_, fh_, partial_, off_;
  cl::Range global_, global_obj_, local_;
  std::size_t groups_ = 0;
};

// ---- double-precision CPU references of the kernels (same layout, same formulas) -------------

/// The objective D of nmf_objective; `fh` (optional) gets FH on Omega.
double reference_objective(const NmfLayout& lay, const NmfData& d, const std::vector<float>& F,
                           const std::vector<float>& H, std::vector<double>* fh = nullptr);
/// nmf_update_h, written as the definition (sum over the entries (i, k) whose exit is j): the new H.
std::vector<double> reference_update_h(const NmfLayout& lay, const NmfData& d, const std::vector<float>& F,
                                       const std::vector<float>& H);
/// nmf_update_f: the new F; `objective` gets D(F, H) of the inputs.
std::vector<double> reference_update_f(const NmfLayout& lay, const NmfData& d, const std::vector<float>& F,
                                       const std::vector<float>& H, double* objective);

/// Deterministic initial factors: F ~ U(0.9, 1.1), H ~ U(0.9, 1.1) / T on the sample's points (so
/// FH ~ 1: the isotropic term alone, the size of the residual Q), 0 on the padding. Depends only on (seed, channel, t,
/// point).
void initial_factors(const NmfLayout& lay, std::uint64_t seed, int channel, std::vector<float>& F,
                     std::vector<float>& H);

}  // namespace lucent::fit
