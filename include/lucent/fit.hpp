// Fitting a Model to a measured Sample (paper §III-C, DESIGN §1.2): our isotropic term + windowed
// NMF, the SubEdit baseline, and the Table-I errors and reconstruction used to compare them.
#pragma once
#include "lucent/export.hpp"
#include <cstdint>
#include <string>
#include <vector>

#include "lucent/context.hpp"
#include "lucent/model.hpp"
#include "lucent/progress.hpp"
#include "lucent/sample.hpp"

LUCENT_API_BEGIN
namespace lucent {

/// The NMF objective minimised by the multiplicative updates over the window mask Omega.
enum class NmfLoss {
  /// KL(P || G o FH) weighted by the isotropic term G: the bright core, which dominates the
  /// Table-I error, dominates the fit. Default (lower measured error, docs/fitting.md).
  GKL,
  /// The paper's rule (§III-C, after Peers et al. 2006): KL(Q || FH) of the residual Q = P / G,
  /// every window entry weighted alike, so the dim and noisy tail counts as much as the core.
  Residual,
};
const char* to_string(NmfLoss loss);
/// "gkl" / "residual"; throws InputError otherwise.
NmfLoss nmf_loss_from_string(const std::string& text);

/// Largest number of NMF terms fit_model() accepts (the kernels keep a row of F in registers).
constexpr int kMaxTerms = 128;

struct FitOptions {
  int terms = 16;  ///< T, 1..kMaxTerms
  int knots = 8;   ///< S radial knots of the isotropic term (paper: 8)
  /// Explicit knot radii in pixels (r_0 = 0, increasing; `knots` is then their count): e.g. from
  /// choose_knot_radii(). Empty: RadialKnots::for_window(knots, R), geometric spacing.
  std::vector<float> knot_radii;
  int max_iterations = 300;  ///< iteration cap per channel
  /// Stop when the relative objective decrease per iteration falls below this.
  double tolerance = 1e-4;
  /// Evaluate the objective (stopping test, undo of a rising over-relaxed run, extrapolation,
  /// progress) every this many iterations. 10 converged in fewer iterations than 5 on every
  /// sample measured (the extrapolation then steps along 10 iterations' direction) and costs
  /// half the evaluations (docs/fitting.md, "Stopping").
  int objective_every = 10;
  /// Exponent omega of the multiplicative step X <- X (num / den)^omega. 1 is the plain rule,
  /// monotone by construction; 1.8 (default) needs about half the iterations for the same
  /// objective on our data. The fit checks D at every evaluation and, should it have risen,
  /// restores the previous factors and goes on with omega = 1. Range [1, 2].
  double overrelaxation = 1.8;
  /// Geometric extrapolation at each objective evaluation, X <- X (X / X_prev)^beta from the
  /// factors of the previous evaluation: the first beta; it grows 1.5x after each step that
  /// lowered D (up to 4) and halves after one that did not (which is undone). 0 switches it off.
  /// Measured: about 20% fewer iterations to a lower objective (docs/fitting.md). Range [0, 4].
  double extrapolation = 1.0;
  /// c_sparse of §III-C, subtracted from the residual Q = P / G (dimensionless, so independent of
  /// the units of R_d): the fit target is max(Q - c_sparse, eps). Paper range 0.01 - 0.2.
  double sparsity = 0.01;
  NmfLoss loss = NmfLoss::GKL;
  /// Iterations of the reconstruction-aware refinement after the NMF (src/fit/refine.hpp): the
  /// knots of G and F, H refined against the error of R^_d itself (a point-weighted KL divergence)
  /// by monotone multiplicative steps. Measured: 16-32% lower average L1 error on the noise-free
  /// anisotropic analogs (docs/results.md). 0 keeps the paper's factorisation as it is.
  int refine_iterations = 15;
  /// First step exponent of the refinement, X (num / den)^omega; a step that raised the objective
  /// is undone and redone with the monotone omega = 1 (src/fit/refine.hpp). 1 = plain MM steps;
  /// 1.5 reaches in 20 iterations what 30 plain ones reach (docs/fitting.md).
  double refine_overrelaxation = 1.5;
  std::uint64_t seed = 1;      ///< deterministic initialisation of F and H
  bool compute_errors = true;  ///< fill Model::fit.errors against the sample
};

/// One objective evaluation of the NMF of one channel: where the objective-vs-time curve of a fit
/// comes from (`lucent bench fit`, docs/fitting.md).
struct FitTracePoint {
  int channel = 0;
  int iteration = 0;     ///< multiplicative iterations done in this channel
  double seconds = 0;    ///< since the start of the fit
  double objective = 0;  ///< D of the channel's factors
};

/// Fits our model: symmetrise, isotropic term by NNLS on the knots, NMF on the device (kernels/nmf.cl)
/// per channel. Throws InputError for bad options (T out of range, knots < 2) or an empty / all-zero
/// sample; ClError/BuildError for device failures. `progress` gets the objective as status; `trace`
/// (optional) every objective evaluation.
Model fit_model(const Context& ctx, const Sample& sample, const FitOptions& options = {},
                const ProgressFn& progress = {}, std::vector<FitTracePoint>* trace = nullptr);

/// Whether every kernel fit_model() runs for a width x height sample of window radius `radius`
/// with `options` is already built, in this process or in the on-disk program cache.
bool fit_kernels_cached(const Context& ctx, int width, int height, int radius, const FitOptions& options = {});
/// Builds those kernels and runs each once on placeholder data, so that the device's compiler
/// does its work now (stored by the program cache and, on PoCL, by its own kernel cache). The
/// `lucent` tool calls it in a child process before loading a sample whose kernels are not
/// cached: PoCL keeps ~120 MB of compiler state for the life of a process that compiled, so a
/// fit that only loads cached kernels peaks far lower (docs/fitting.md, memory).
void prepare_fit_kernels(const Context& ctx, int width, int height, int radius, const FitOptions& options = {});

/// One term count tried by fit_auto_terms().
struct TermsCurvePoint {
  int terms = 0;
  double l1_avg = 0;              ///< Table-I average L1 against the fitted sample
  double l1_avg_independent = 0;  ///< against the independent acquisition (0 without one)
  double seconds = 0;             ///< fit time
};

/// What fit_auto_terms() chose, the curve it used, and the chosen model.
struct TermsChoice {
  int terms = 0;
  std::string rule;  ///< "target-error" or "independent"
  std::vector<TermsCurvePoint> curve;
  Model model;
};

/// Options of fit_auto_terms(): at least one of a target error and an independent acquisition.
struct AutoTermsOptions {
  /// Smallest T whose average L1 against the fitted sample is <= this (ignored when <= 0).
  double target_error = 0;
  /// With an independent acquisition (other seed, same photons): T where its average L1 stops
  /// improving by more than `min_gain` (relative) from one tried T to the next (more terms fit
  /// noise): the smallest T within min_gain of the best one seen.
  const Sample* independent = nullptr;
  double min_gain = 0.005;
  int max_terms = 64;
};

/// `lucent fit --terms auto`: fits T = 1, 2, 4, 8, 12, 16, 24, 32, 48, 64 (up to max_terms) with
/// `base`'s other options, and with a target error bisects between the last T that missed it
/// and the first that met it. Throws InputError when neither rule is given, the independent
/// sample's geometry differs, or no T up to max_terms meets the target.
TermsChoice fit_auto_terms(const Context& ctx, const Sample& sample, const FitOptions& base,
                           const AutoTermsOptions& options, const ProgressFn& progress = {});

struct SubEditOptions {
  int samples = 8;          ///< radial knots per point and channel (raise it to match our storage)
  int sweeps = 30;          ///< cap on alternating-NNLS sweeps over all points
  double tolerance = 1e-5;  ///< stop when the relative least-squares change of a sweep is below
  bool compute_errors = true;
};

/// Fits the SubEdit baseline R_d(xi,xo) ~ sqrt(P_xi(r) P_xo(r)) by its own least-squares fit
/// (alternating NNLS on sqrt P, src/fit/subedit.cpp). Throws InputError like fit_model().
Model fit_subedit(const Sample& sample, const SubEditOptions& options = {}, const ProgressFn& progress = {});

/// Number of radial samples at which SubEdit stores as many floats per point as our model with
/// `terms` and `knots`: S + 2 T.
inline int subedit_samples_for_equal_storage(int terms, int knots) {
  return knots + 2 * terms;
}

/// Table-I errors of `model` against the measured `sample` (DESIGN §1.3). Throws InputError when
/// the geometry (size, window radius) differs or the sample holds no energy.
ModelErrors evaluate(const Sample& sample, const Model& model);

/// The same errors between two samples of one geometry, `other` taking the reconstruction's place:
/// e.g. two acquisitions of one material with different seeds give the noise floor.
ModelErrors evaluate(const Sample& sample, const Sample& other);

/// Estimated relative L2 error of a model against the noise-free response, from two independent
/// acquisitions of equal photon count: `l2_independent` = ||d2 - m|| / ||d2|| (the model fitted to
/// d1, evaluated on d2) and `l2_noise_floor` = ||d2 - d1|| / ||d2||. With independent zero-mean
/// noise, E||d2 - m||^2 = ||t - m||^2 + E||n||^2 and E||d2 - d1||^2 = 2 E||n||^2, so
/// ||t - m|| / ||t|| = sqrt((a^2 - n^2/2) / (1 - n^2/2)) (0 when the model is within the noise).
double noise_free_l2(double l2_independent, double l2_noise_floor);

/// Timing of the NMF iteration (one channel: H update + F update, objective off) on `ctx`'s device,
/// from the initial factors and again where a fit spends most of its iterations: after
/// `converge_iterations` iterations of the fit's own loop (docs/fitting.md, "roofline").
struct NmfBenchmark {
  int terms = 0;
  int iterations = 0;                          ///< timed iterations per phase (after one warm-up)
  int vector_width = 0;                        ///< points per work-item the kernels were built for
  double seconds_per_iteration = 0;            ///< best of the timed iterations from the initial factors
  double seconds_per_iteration_converged = 0;  ///< best of the timed iterations after convergence
  /// Mean wall time per iteration of the fit's loop (objective every few iterations and the
  /// normalisation included) over the converge phase: what a fit spends per iteration.
  double seconds_per_fit_iteration = 0;
  /// Process CPU seconds per iteration (all host threads; the best from the initial factors):
  /// less sensitive than wall time to other jobs on a shared machine.
  double cpu_seconds_per_iteration = 0;
  int converge_iterations = 0;
  double subnormal_fraction = 0;   ///< of the factor values after the converge phase
  double flops_per_iteration = 0;  ///< 12 T per valid window entry (see docs/fitting.md)
  double bytes_per_iteration = 0;  ///< the entry arrays streamed once per update
  double gflops = 0;               ///< from seconds_per_iteration
  bool device_timed = false;       ///< device (profiling) time rather than host wall time
};

/// Times `iterations` NMF iterations of channel 0 of `sample` at `terms` terms, before and after
/// `converge_iterations` iterations of the fit loop (0 skips the second phase).
NmfBenchmark time_nmf(const Context& ctx, const Sample& sample, int terms, int iterations = 5,
                      NmfLoss loss = NmfLoss::GKL, int converge_iterations = 100);

/// The roofline of one NMF iteration: max(flops / fp32 peak, bytes / copy bandwidth), both peaks
/// measured by `lucent bench peak` (measure_peak()) in the same run.
inline double nmf_roofline_seconds(const NmfBenchmark& b, double peak_gflops, double copy_gbps) {
  const double compute = peak_gflops > 0 ? b.flops_per_iteration / (peak_gflops * 1e9) : 0.0;
  const double memory = copy_gbps > 0 ? b.bytes_per_iteration / (copy_gbps * 1e9) : 0.0;
  return compute > memory ? compute : memory;
}

/// R^_d of every valid window entry as a Sample of the model's geometry (for `eval --recon`).
Sample reconstruct(const Model& model);

/// Largest |R_d| (1/mm^2) the float32 fits accept: measured, fits break near 1e36-1e37 (sums of
/// squares overflow); a physical R_d is at most 1 / pitch^2.
constexpr double kMaxFittableValue = 1e30;

/// Throws InputError (naming `sample_name` and the first offending point, offset and channel)
/// when the sample cannot be fitted: no points, a NaN/Inf or a value above kMaxFittableValue,
/// or no positive finite value in its valid windows.
void check_fittable(const Sample& sample, const std::string& sample_name = {});

}  // namespace lucent
LUCENT_API_END
