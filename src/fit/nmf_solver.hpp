// Host side of the windowed NMF of one channel (kernels/nmf.cl): owns the device buffers of the
// fit target q, the weights w and the padded factors, launches the update kernels and normalises.
// Also the double-precision CPU references of every kernel (nmf_reference.cpp), used by the tests.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "cl/runtime.hpp"
#include "fit/nmf_layout.hpp"
#include "lucent/context.hpp"

namespace lucent::fit {

/// Device seconds of the launches of one iteration (0 without a profiling context).
struct NmfTiming {
  double update_h = 0, update_f = 0;
};

class NmfSolver {
 public:
  /// Builds the kernels for `layout.T` (cached per process by the runtime).
  NmfSolver(const Context& ctx, const NmfLayout& layout);

  const NmfLayout& layout() const { return lay_; }

  /// Upload the fit target q and its weights w (each layout.entry_floats() floats; both 0 off
  /// Omega). Separate calls so the caller can free one host array before building the other.
  void set_target(const float* q);
  void set_weights(const float* w);
  void set_data(const float* q, const float* w) { set_target(q); set_weights(w); }
  /// Uploads padded F and H (each layout.factor_floats(); the padding must be 0).
  void set_factors(const std::vector<float>& F, const std::vector<float>& H);
  void get_factors(std::vector<float>& F, std::vector<float>& H);

  /// D(F, H) = sum_Omega w (FH - q + q log(q / FH)) of the current factors.
  double objective();
  /// One multiplicative iteration: H update, then F update. Returns D(F_old, H_new), the objective
  /// between the two half steps (non-increasing from iteration to iteration, like D itself).
  double iterate(NmfTiming* timing = nullptr);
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
  double sum_partials();
  void set_geometry(cl::Kernel& k, unsigned first) const;

  cl::Runtime& rt_;
  NmfLayout lay_;
  cl::Kernel k_obj_, k_h_, k_f_;
  cl::Buffer q_, w_, F_, H_, fh_, partial_;
  cl::Range global_, local_;
  std::size_t groups_ = 0;
};

// ---- double-precision CPU references of the kernels (same layout, same formulas) -------------

/// The objective D of nmf_objective; `fh` (optional) gets FH on Omega.
double reference_objective(const NmfLayout& lay, const std::vector<float>& q, const std::vector<float>& w,
                           const std::vector<float>& F, const std::vector<float>& H, std::vector<double>* fh = nullptr);
/// nmf_update_h: returns the new H (padded layout).
std::vector<double> reference_update_h(const NmfLayout& lay, const std::vector<float>& q, const std::vector<float>& w,
                                       const std::vector<float>& F, const std::vector<float>& H);
/// nmf_update_f: returns the new F; `objective` gets D(F, H) of the inputs.
std::vector<double> reference_update_f(const NmfLayout& lay, const std::vector<float>& q, const std::vector<float>& w,
                                       const std::vector<float>& F, const std::vector<float>& H, double* objective);

/// Deterministic initial factors: F ~ U(0.5, 1.5), H ~ U(0.5, 1.5) / T on the sample's points (so
/// FH ~ 1, the size of the residual Q), 0 on the padding. Depends only on (seed, channel, t, point).
void initial_factors(const NmfLayout& lay, std::uint64_t seed, int channel, std::vector<float>& F,
                     std::vector<float>& H);

}  // namespace lucent::fit
