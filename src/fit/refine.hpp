// Reconstruction-aware refinement (kernels/nmf_refine.cl): after the NMF, the knots of G and the
// factors F, H are refined against the error of the reconstruction R^_d = sqrt(P^_xi(d) P^_xo(-d))
// (eq. 3) itself, by multiplicative MM steps that never increase the objective, keep everything
// non-negative and leave the model's form (and so its reciprocity) unchanged. Plus the
// double-precision CPU references of the kernel.
#pragma once
#include <vector>

#include "cl/runtime.hpp"
#include "fit/nmf_layout.hpp"
#include "fit/nmf_solver.hpp"
#include "lucent/context.hpp"
#include "lucent/model.hpp"
#include "lucent/sample.hpp"

namespace lucent::fit {

/// Point weights of the refinement objective: 1 / (energy of the point's valid window, summed
/// over channels), the normalisation of the Table-I error e(x_i); 0 for points without energy.
std::vector<float> refine_point_weights(const Sample& sample);

/// The targets beta_e = (w_i R_d(i, i+d) + w_o R_d(i+d, i)) / 2 of channel c in `lay`'s entry layout
/// (kNoEntry where the exit is outside the sample). Symmetric: beta(i, d) == beta(i + d, -d).
std::vector<float> refine_targets(const Sample& sample, int c, const NmfLayout& lay, const std::vector<float>& w);
/// The point rows [y0, y1) of refine_targets() into `out` (from entry lay.row_begin(y0) on).
void refine_target_rows(const Sample& sample, int c, const NmfLayout& lay, const std::vector<float>& w, int y0, int y1,
                        float* out);

/// What the refinement of one channel works on (host arrays): targets and weights as above, the
/// knot values [i][s] and F, H on the factor grid (NmfSolver::get_factors()).
struct RefineState {
  std::vector<float> iso, F, H;
};

class ReconRefiner {
 public:
  ReconRefiner(const Context& ctx, const NmfLayout& layout, const RadialKnots& knots,
               const NmfTuning* tuning = nullptr);

  /// The build options of nmf_refine.cl for `layout` and S knots (what the constructor builds).
  static std::string program_options(const NmfLayout& layout, int S);

  /// Uploads the targets (layout.entry_floats()) and the point weights (W x H, row-major).
  void set_data(const std::vector<float>& beta, const std::vector<float>& weights);
  /// The same without the whole target array on the host: targets of channel c built and
  /// uploaded in blocks of point rows.
  void set_data(const Sample& sample, int c, const std::vector<float>& weights);
  /// Frees the targets, the weights and the state on the device (before the next channel's NMF
  /// allocates its P): set_data() and set_state() again before the next run.
  void release_data();
  /// Targets allocated but not written and zero weights: only for running the kernel once so
  /// that the driver compiles it (prepare_fit_kernels()); what it computes then means nothing.
  void allocate_data();
  void set_state(const RefineState& s);
  RefineState state();
  /// state(), then release_data(); the targets are freed before the state is read back, so the
  /// host copy never adds to the peak memory of a fit.
  RefineState take_state();

  /// J = sum_e Om_e (R^_e - m_e + m_e log(m_e / R^_e)) of the current state (see the kernel).
  double objective();
  /// One refinement iteration: F, then H, then (with `knots`) the knots of G; returns J after it.
  /// omega > 1: the over-relaxed steps X (num / den)^omega, which may raise J (see run()).
  double iterate(bool knots = true, double omega = 1.0);
  /// `iterations` iterations starting with over-relaxation `omega`: a step that raised J is undone
  /// and redone with omega = 1 (the MM step), and omega falls halfway to 1; J never rises.
  /// Returns J after every iteration (J before the first is objective()).
  std::vector<double> run(int iterations, double omega);
  int rejected() const { return rejected_; }  ///< over-relaxed steps undone by run()

 private:
  void launch(int mode, bool update_h, double omega = 1.0);
  void finish_iteration(double omega);  ///< H and knots updates after an F update into out_
  double sum_partials();
  void save_before();     ///< F_, H_, knots_ -> the *_before_ copies, on the device
  void restore_before();  ///< and back

  cl::Runtime& rt_;
  NmfLayout lay_;
  RadialKnots knots_def_;
  NmfTuning tune_;
  cl::Kernel k_;
  cl::Buffer B_, w_, knots_, knots_out_, hat_, F_, H_, out_, partial_;
  cl::Buffer F_before_, H_before_, knots_before_;  ///< the state before an over-relaxed step
  cl::Range global_, local_;
  std::size_t groups_ = 0;
  int rejected_ = 0;
};

// ---- double-precision CPU references ---------------------------------------------------------

/// J of `s` (beta, w as for set_data()).
double reference_refine_objective(const NmfLayout& lay, const RadialKnots& knots, const std::vector<float>& beta,
                                  const std::vector<float>& w, const RefineState& s);
/// One block update of `s` in place: which = 0 (F), 1 (H) or 2 (the knots); X (num / den)^omega.
void reference_refine_update(const NmfLayout& lay, const RadialKnots& knots, const std::vector<float>& beta,
                             const std::vector<float>& w, RefineState& s, int which, double omega = 1.0);

}  // namespace lucent::fit
