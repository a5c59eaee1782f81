// time_nmf(): the timing behind `lucent bench nmf` — the NMF iteration of one channel of a real
// sample, kernels warmed up first (PoCL compiles per local size on the first launch).
#include <algorithm>
#include <chrono>

#include "fit/nmf_solver.hpp"
#include "fit/profile.hpp"
#include "lucent/error.hpp"
#include "lucent/fit.hpp"

namespace lucent {

NmfBenchmark time_nmf(const Context& ctx, const Sample& sample, int terms, int iterations, NmfLoss loss) {
  if (terms < 1 || terms > kMaxTerms)
    throw InputError("", "--terms", "terms must be in 1.." + std::to_string(kMaxTerms));
  if (iterations < 1) throw InputError("", "--timing-iterations", "need at least one timed iteration");
  check_fittable(sample);
  const RadialKnots knots = RadialKnots::for_window(8, std::max(sample.radius(), 1));
  const fit::NmfLayout lay =
      fit::nmf_layout(sample.width(), sample.height(), sample.radius(), terms, fit::nmf_tuning(ctx));
  std::vector<float> P = fit::symmetric_profiles(sample, 0, lay);
  std::vector<float> iso = fit::fit_isotropic(lay, P, knots);
  fit::clean_knots(iso, knots.size());
  fit::NmfSolver solver(ctx, lay, knots.size());
  solver.set_data(fit::NmfData{&P, &iso, knots, loss, 0.01});
  std::vector<float>().swap(P);
  std::vector<float> F, H;
  fit::initial_factors(lay, 1, 0, F, H);
  solver.set_factors(F, H);
  solver.iterate(false);  // warm-up: builds and specialises the kernels
  ctx.runtime()->finish();
  NmfBenchmark b;
  b.terms = terms;
  b.iterations = iterations;
  b.device_timed = ctx.profiling();
  b.seconds_per_iteration = 1e300;
  for (int it = 0; it < iterations; ++it) {
    fit::NmfTiming t;
    const auto start = std::chrono::steady_clock::now();
    solver.iterate(false, &t);
    ctx.runtime()->finish();
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    b.seconds_per_iteration = std::min(b.seconds_per_iteration, b.device_timed ? t.update_h + t.update_f : wall);
  }
  b.flops_per_iteration = fit::NmfSolver::flops_per_iteration(sample.valid_entries(), terms);
  b.gflops = b.flops_per_iteration / b.seconds_per_iteration * 1e-9;
  return b;
}

}  // namespace lucent
