// Host side of the windowed NMF of one channel (kernels/nmf.cl): the device tuning, the buffers of
// the profile, the knots and the factors, the update launches and the normalisation. Also the
// double-precision CPU references of every kernel (nmf_reference.cpp), used by the tests.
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

/// Updated factor values below this become 0 (kernels/nmf.cl FLOOR): the target q = P / G is
/// dimensionless and F is normalised to mean 1, so 1e-12 is far below anything that changes FH,
/// and the factors never hold subnormal floats, which CPUs process up to 100x slower.
constexpr double kNmfFloor = 1e-12;

/// How the kernels are laid out on a device: points per work-item (vector width), points per
/// entry block and the work-group shape. From the device (nmf_tuning()) or set by tests.
struct NmfTuning {
  int vector_width = 8;
  int entry_block = 0;  ///< 0: the vector width
  int local_x = 1, local_y = 8;
  /// Loop shape of kernels/nmf.cl: per window row, FH first, then the sums in blocks of
  /// `term_block` terms (CPUs), or one pass per offset (false: GPUs).
  bool row_pass = false;
  int term_block = 8;         ///< terms per block of sums (2 term_block accumulators in registers)
  bool newton_recip = false;  ///< reciprocal by Newton steps instead of a divide (CPUs)
  /// Row passes only: point rows per work-item (each load of the other factor's row serves all
  /// of them), and terms of X in registers per block of the FH pass (0: all T, up to 16 / rows).
  int rows_per_item = 1;
  int fh_block = 0;
};

/// The tuning for `ctx`'s device: on CPUs one work-item holds the device's native float vector
/// width of points (PoCL: 16 with AVX-512, 8 with AVX2), on GPUs one point, with entry blocks of
/// 32 so that a warp reads contiguous floats. $LUCENT_NMF_VW overrides the width (1, 2, 4, 8, 16),
/// $LUCENT_NMF_TB the term block (1..32), $LUCENT_NMF_ROWPASS (0 / 1) the loop shape,
/// $LUCENT_NMF_RB the rows per work-item (1..4) and $LUCENT_NMF_TA the FH term block (1..32).
NmfTuning nmf_tuning(const Context& ctx);

/// The layout of a W x H, radius R, T-term problem for `tuning`.
inline NmfLayout nmf_layout(int W, int H, int R, int T, const NmfTuning& tuning) {
  return NmfLayout(W, H, R, T, tuning.vector_width, tuning.entry_block);
}

/// Hat weights of every window offset k as float4 (w0, w1, s, o): G(|d_k|) = w0 v[s] + w1 v[s + 1],
/// o the bits of the int s * grid_plane() (the offset of knot plane s, read by the kernels).
std::vector<float> nmf_hat_table(const NmfLayout& lay, const RadialKnots& knots);
/// Knot values [i][s] as S planes on the zero-bordered factor grid, plus one zero plane.
std::vector<float> nmf_knot_grid(const NmfLayout& lay, const std::vector<float>& iso, int S);
/// A per-point array (W x H, row-major) as one plane of the factor grid.
std::vector<float> nmf_point_grid(const NmfLayout& lay, const std::vector<float>& v);

/// The windowed NMF of one channel on the device: the solver other parts of lucent (the fit, the
/// editor's local refits) drive. Data and factors are in the NmfLayout given at construction.
class NmfSolver {
 public:
  /// Builds the kernels for `layout` (its T and vector width) and `knots` radial knots (cached
  /// by the runtime). `floor`: see kNmfFloor (0 keeps every value). The work-group shape comes
  /// from nmf_tuning() unless given.
  NmfSolver(const Context& ctx, const NmfLayout& layout, int knots, double floor = kNmfFloor,
            const NmfTuning* tuning = nullptr);

  const NmfLayout& layout() const { return lay_; }
  /// The build options of nmf.cl for `layout` (what the constructor builds).
  static std::string program_options(const NmfLayout& layout, double floor, const NmfTuning& tuning);

  /// Uploads the profile P (layout.entry_floats(); -1 off the sample). Replaces the previous one.
  void set_profiles(const std::vector<float>& P);
  /// Allocates P on the device for row-block uploads (stream_profiles() with write_profile_rows()).
  void allocate_profiles();
  /// Writes point rows [y0, y1) of P (lay.row_begin(y1) - lay.row_begin(y0) floats).
  void write_profile_rows(int y0, int y1, const std::vector<float>& rows);
  /// Frees every per-channel device buffer (P, knots, F, H, FH) while the refinement runs: the next
  /// channel sets the profiles, the isotropic term and the factors again.
  void release_buffers();
  /// Uploads the isotropic knots (points x S, [i][s]) onto the knot grid and the hat weights of
  /// every window offset: both updates form G from them (eq. 2).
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
  /// Uploads F and H on the factor grid (each layout.factor_floats(); the border must be 0).
  void set_factors(const std::vector<float>& F, const std::vector<float>& H);
  void get_factors(std::vector<float>& F, std::vector<float>& H);
  /// The same in the Model's unpadded form (F [i][t], H [t][j]).
  void set_factors(const Factors& f);
  void get_factors(Factors& f);

  /// D(F, H) = sum_Omega w (FH - q + q log(q / FH)) of the current factors.
  double objective();
  /// One multiplicative iteration: H update, then F update. With `with_objective` returns
  /// D(F_old, H_new), the objective between the two half steps (non-increasing from iteration to
  /// iteration, like D itself); without it (saves the log of every entry) returns NaN.
  double iterate(bool with_objective = true, NmfTiming* timing = nullptr);
  /// Rescales every column of F to mean 1 over the sample's points and the matching row of H by
  /// the inverse, so FH (and D) is unchanged while F and H stay well scaled. The updates commute
  /// with this rescaling, so how often it runs changes only rounding.
  void normalize();
  /// The same rescaling on host copies of the factors (get_factors() layout).
  static void normalize(const NmfLayout& lay, std::vector<float>& F, std::vector<float>& H);
  /// FH on Omega in the entry layout (0 where w == 0); returns the objective as well.
  double reconstruct(std::vector<float>& fh);

  /// Floating-point operations of one iterate() as counted for GFLOP/s: per valid entry 2T for
  /// FH plus 4T for the numerator and denominator sums, in each of the two updates.
  static double flops_per_iteration(std::size_t valid_entries, int T) { return 12.0 * T * double(valid_entries); }
  /// The fewest bytes one iterate() must move from memory: each update streams P once (the
  /// factors and knots, a few MB, stay in cache). See the roofline in docs/fitting.md.
  double bytes_per_iteration() const { return 2.0 * double(lay_.entry_floats()) * sizeof(float); }

 private:
  double launch(bool update_h, int mode, bool with_objective, bool write_fh, double* seconds = nullptr);
  double sum_partials();

  cl::Runtime& rt_;
  NmfLayout lay_;
  NmfTuning tune_;
  cl::Kernel k_;
  int S_;
  NmfLoss loss_ = NmfLoss::GKL;
  float c_sparse_ = 0;
  float omega_ = 1;
  cl::Buffer P_, knots_, hat_, F_, H_, fh_, partial_;
  cl::Range global_, local_;
  std::size_t groups_ = 0;
};

// ---- double-precision CPU references of the kernels (same layout, same formulas) -------------

/// The objective D of nmf_objective; `fh` (optional) gets FH on Omega.
double reference_objective(const NmfLayout& lay, const NmfData& d, const std::vector<float>& F,
                           const std::vector<float>& H, std::vector<double>* fh = nullptr);
/// nmf_update_h, written as the definition (sum over the entries (i, k) whose exit is j): the new H,
/// H (num / den)^omega.
std::vector<double> reference_update_h(const NmfLayout& lay, const NmfData& d, const std::vector<float>& F,
                                       const std::vector<float>& H, double omega = 1.0);
/// nmf_update_f: the new F, F (num / den)^omega; `objective` gets D(F, H) of the inputs.
std::vector<double> reference_update_f(const NmfLayout& lay, const NmfData& d, const std::vector<float>& F,
                                       const std::vector<float>& H, double* objective, double omega = 1.0);

/// Deterministic initial factors: F ~ U(0.9, 1.1), H ~ U(0.9, 1.1) / T on the sample's points (so
/// FH ~ 1: the isotropic term alone, the size of the residual Q), 0 on the padding. Depends only on (seed, channel, t,
/// point).
void initial_factors(const NmfLayout& lay, std::uint64_t seed, int channel, std::vector<float>& F,
                     std::vector<float>& H);

}  // namespace lucent::fit
