// fit_model(): our representation end to end (paper §III-C, DESIGN §1.2): per channel symmetrise,
// fit the isotropic term, build the NMF target on Omega, run the multiplicative updates on the
// device until the objective settles, and store knots and unpadded factors in the Model.
#include "lucent/fit.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "cl/runtime.hpp"
#include "fit/nmf_driver.hpp"
#include "fit/nmf_solver.hpp"
#include "fit/profile.hpp"
#include "fit/refine.hpp"
#include "lucent/error.hpp"

namespace lucent {

const char* to_string(NmfLoss loss) {
  return loss == NmfLoss::GKL ? "gkl" : "residual";
}

NmfLoss nmf_loss_from_string(const std::string& text) {
  if (text == "gkl") return NmfLoss::GKL;
  if (text == "residual") return NmfLoss::Residual;
  throw InputError("", "--loss", "unknown NMF loss '" + text + "' (expected gkl or residual)");
}

void check_fittable(const Sample& sample, const std::string& name) {
  if (sample.points() == 0 || sample.data().empty()) throw InputError(name, "", "the sample is empty");
  const Window& win = sample.window();
  auto where = [&](int c, int i, int k) {
    return "point (" + std::to_string(sample.px(i)) + ", " + std::to_string(sample.py(i)) + ") offset (" +
           std::to_string(win.dx(k)) + ", " + std::to_string(win.dy(k)) + ") channel " + "RGB"[c];
  };
  bool positive = false;
  for (int c = 0; c < kChannels; ++c)
    for (int i = 0; i < sample.points(); ++i)
      for (int k = 0; k < sample.window_size(); ++k) {
        const float v = sample.at(c, i, k);
        if (!std::isfinite(v)) throw InputError(name, where(c, i, k), "value is NaN or Inf");
        // Finite but near FLT_MAX: the fit's float32 sums and squares would overflow (to a NaN
        // model, or an all-zero one); no physical R_d comes near (it is at most 1 / pitch^2).
        if (std::fabs(v) > kMaxFittableValue) {
          char text[256];
          std::snprintf(text, sizeof text,
                        "R_d = %g 1/mm^2 is too large to fit in float32 (at most %g; at pitch %g mm a whole "
                        "window albedo of 1 in one pixel is %g): is the sample's scale right?",
                        double(v), kMaxFittableValue, sample.pitch_mm(), 1 / (sample.pitch_mm() * sample.pitch_mm()));
          throw InputError(name, where(c, i, k), text);
        }
        positive = positive || (v > 0 && sample.valid(i, k));
      }
  if (!positive)
    throw InputError(name, "", "the sample holds no positive value in any valid window entry: nothing to fit");
}

namespace {

void check_options(const FitOptions& o) {
  if (o.terms < 1 || o.terms > kMaxTerms)
    throw InputError(
        "", "--terms",
        "the number of NMF terms must be in 1.." + std::to_string(kMaxTerms) + ", got " + std::to_string(o.terms));
  if (!o.knot_radii.empty() && int(o.knot_radii.size()) != o.knots)
    throw InputError("", "--knots", "the explicit knot radii must number `knots`");
  if (o.knots < 2 || o.knots > 256)
    throw InputError("", "--knots", "need 2..256 radial knots, got " + std::to_string(o.knots));
  if (o.max_iterations < 1) throw InputError("", "--iterations", "need at least one iteration");
  if (!(o.sparsity >= 0) || !(o.sparsity < 1)) throw InputError("", "--sparsity", "c_sparse must be in [0, 1)");
  if (!(o.tolerance >= 0)) throw InputError("", "--tolerance", "the tolerance must be >= 0");
  if (o.objective_every < 1) throw InputError("", "--objective-every", "must be >= 1");
  if (!(o.overrelaxation >= 1) || !(o.overrelaxation <= 2))
    throw InputError("", "--overrelaxation", "the step exponent must be in [1, 2]");
  if (o.refine_iterations < 0) throw InputError("", "--refine", "the refinement iteration count must be >= 0");
  if (!(o.refine_overrelaxation >= 1) || !(o.refine_overrelaxation <= 3))
    throw InputError("", "--refine-overrelaxation", "the refinement step exponent must be in [1, 3]");
  if (!(o.extrapolation >= 0) || !(o.extrapolation <= 4))
    throw InputError("", "--extrapolation", "the extrapolation exponent must be in [0, 4]");
}

// Copies the padded device factors into the model's unpadded F [i][t] and H [t][j].
void store_factors(const fit::NmfLayout& lay, const std::vector<float>& F, const std::vector<float>& H, Factors& out) {
  for (int t = 0; t < lay.T; ++t)
    for (int y = 0; y < lay.H; ++y)
      for (int x = 0; x < lay.W; ++x) {
        const int i = y * lay.W + x;
        out.f(i, t) = F[lay.factor(t, x, y)];
        out.h(t, i) = H[lay.factor(t, x, y)];
      }
}

// The reconstruction-aware refinement of one channel (src/fit/refine.hpp), in place.
void refine_channel(fit::ReconRefiner& r, const Sample& sample, int c, const std::vector<float>& weights,
                    int iterations, double omega, fit::RefineState& st) {
  r.set_data(sample, c, weights);
  r.set_state(st);
  st = fit::RefineState();  // on the device now
  r.run(iterations, omega);
  st = r.take_state();  // and frees the device buffers: one entry array on the device at any time
}

}  // namespace

namespace {
RadialKnots fit_knots(const FitOptions& o, int radius) {
  return o.knot_radii.empty() ? RadialKnots::for_window(o.knots, std::max(radius, 1)) : RadialKnots(o.knot_radii);
}
void check_shape(int width, int height, int radius) {
  if (width < 1 || height < 1 || radius < 1)
    throw InputError("", "", "fitting needs a sample of at least 1 x 1 points and a window radius of at least 1");
}
}  // namespace

bool fit_kernels_cached(const Context& ctx, int width, int height, int radius, const FitOptions& o) {
  check_options(o);
  check_shape(width, height, radius);
  const fit::NmfTuning tune = fit::nmf_tuning(ctx);
  const fit::NmfLayout lay = fit::nmf_layout(width, height, radius, o.terms, tune);
  const cl::Runtime& rt = *ctx.runtime();
  if (!rt.program_cached("nmf.cl", fit::NmfSolver::program_options(lay, fit::kNmfFloor, tune))) return false;
  return o.refine_iterations == 0 ||
         rt.program_cached("nmf_refine.cl", fit::ReconRefiner::program_options(lay, fit_knots(o, radius).size()));
}

void prepare_fit_kernels(const Context& ctx, int width, int height, int radius, const FitOptions& o) {
  check_options(o);
  check_shape(width, height, radius);
  const fit::NmfLayout lay = fit::nmf_layout(width, height, radius, o.terms, fit::nmf_tuning(ctx));
  const RadialKnots knots = fit_knots(o, radius);
  const int S = knots.size();
  // Placeholder data: P allocated but not written (the kernel's results are not used), zero
  // knots and factors. One iteration launches every variant of the update fit_model() runs.
  std::vector<float> iso(std::size_t(lay.points()) * S, 0.0f), F(lay.factor_floats(), 0.0f), H = F;
  {
    fit::NmfSolver solver(ctx, lay, S);
    solver.allocate_profiles();
    solver.set_isotropic(iso, knots);
    solver.set_factors(F, H);
    solver.iterate(true);
  }
  if (o.refine_iterations > 0) {
    fit::ReconRefiner r(ctx, lay, knots);
    r.allocate_data();
    r.set_state(fit::RefineState{iso, F, H});
    r.run(1, 1.0);
    r.release_data();
  }
  ctx.runtime()->finish();
}

Model fit_model(const Context& ctx, const Sample& sample, const FitOptions& o, const ProgressFn& progress,
                std::vector<FitTracePoint>* trace) {
  check_options(o);
  check_fittable(sample);
  if (sample.radius() < 1) throw InputError("", "", "fitting needs a window radius of at least 1 pixel");
  const auto start = std::chrono::steady_clock::now();
  Model m(
      ModelKind::Ours, sample.width(), sample.height(), sample.radius(), sample.pitch_mm(),
      fit_knots(o, sample.radius()),
      o.terms);
  const fit::NmfLayout lay =
      fit::nmf_layout(sample.width(), sample.height(), sample.radius(), o.terms, fit::nmf_tuning(ctx));
  fit::NmfSolver solver(ctx, lay, m.knot_count());
  solver.set_loss(o.loss, o.sparsity);
  std::unique_ptr<fit::ReconRefiner> refiner;
  std::vector<float> weights;
  if (o.refine_iterations > 0) {
    refiner = std::make_unique<fit::ReconRefiner>(ctx, lay, m.knots());
    weights = fit::refine_point_weights(sample);
  }
  for (int c = 0; c < kChannels; ++c) {
    // P goes to the device in blocks of rows, the isotropic fit accumulating as it passes: the
    // host never holds a whole entry array (peak memory: the sample and one array on the device).
    solver.allocate_profiles();
    std::vector<float> iso = fit::stream_profiles(
        sample, c, lay, m.knots(),
        [&](int y0, int y1, const std::vector<float>& rows) { solver.write_profile_rows(y0, y1, rows); });
    // The device forms q and w from P and the knots (eq. 2).
    solver.set_isotropic(iso, m.knots());
    std::vector<float> F, H;
    fit::initial_factors(lay, o.seed, c, F, H);
    solver.set_factors(F, H);
    F = std::vector<float>();  // on the device now
    H = std::vector<float>();
    const fit::NmfRunResult run = fit::run_nmf(solver, o, c, progress, trace, start);
    m.fit.objective[c] = run.objective;
    m.fit.iterations[c] = run.iterations;
    solver.get_factors(F, H);
    if (refiner) {
      solver.release_buffers();  // the refinement's targets and state take the NMF's place on the device
      fit::RefineState st{std::move(iso), std::move(F), std::move(H)};
      refine_channel(*refiner, sample, c, weights, o.refine_iterations, o.refine_overrelaxation, st);
      iso = std::move(st.iso);
      F = std::move(st.F);
      H = std::move(st.H);
    }
    std::copy(iso.begin(), iso.end(), m.iso(c, 0));
    store_factors(lay, F, H, m.factors(c));
  }
  m.fit.loss = to_string(o.loss);
  m.fit.sparsity = o.sparsity;
  m.fit.seed = o.seed;
  m.fit.max_iterations = o.max_iterations;
  m.fit.tolerance = o.tolerance;
  fit::finish_fit(m, sample, start, o.compute_errors, progress);
  return m;
}

}  // namespace lucent
