// `lucent bench nmf --sample S.exr --terms 1,2,4,...`: per term count the NMF iteration time,
// GFLOP/s and fraction of the device's measured fp32 peak, the fit (all channels, to convergence),
// its Table-I errors against SubEdit at equal storage, sizes, and the noise floor of the data.
#include <fmt/core.h>

#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.hpp"
#include "lucent/bench.hpp"
#include "lucent/error.hpp"
#include "lucent/fit.hpp"
#include "lucent/io.hpp"
#include "model_report.hpp"
#include "progress_bar.hpp"

namespace lucent::cli {

namespace {

struct BenchNmfArgs {
  std::string sample, noise_sample, loss = "gkl";
  std::vector<int> terms{1, 2, 4, 8, 10, 16, 20, 32};
  int iterations = 300, timing_iterations = 10, converge_iterations = 100;
  bool json = false, no_subedit = false, no_fit = false, quiet = false, quick = false;
};

nlohmann::json err_json(const ModelErrors& e) {
  auto st = [](const ErrorStats& s) { return nlohmann::json{{"min", s.min}, {"avg", s.avg}, {"max", s.max}}; };
  return {{"l1", st(e.l1)}, {"l2", st(e.l2)}, {"l2_global", e.l2_global}};
}

struct Row {
  int T = 0;
  NmfBenchmark timing;
  Model ours, sub;
  double fit_seconds_per_iteration = 0;  // NMF loop time of the whole fit / its iterations
};

// Time per iteration of the NMF loops of a fit, from its objective trace (setup excluded).
double fit_seconds_per_iteration(const std::vector<FitTracePoint>& trace) {
  double seconds = 0;
  int iterations = 0;
  for (std::size_t n = 0; n < trace.size(); ++n) {
    const bool last = n + 1 == trace.size() || trace[n + 1].channel != trace[n].channel;
    if (!last) continue;
    std::size_t first = n;
    while (first > 0 && trace[first - 1].channel == trace[n].channel) --first;
    seconds += trace[n].seconds - trace[first].seconds;
    iterations += trace[n].iteration - trace[first].iteration;
  }
  return iterations > 0 ? seconds / iterations : 0.0;
}

void run_bench_nmf(const BenchNmfArgs& a) {
  const Sample s = read_atlas(a.sample);
  check_fittable(s, a.sample);
  if (s.radius() < 1)
    throw InputError(a.sample, "attribute lucent.radius",
                     "fitting needs a window radius of at least 1 pixel, this sample has R = 0");
  Sample noise_sample;  // read and checked before the (long) peak measurement and fits
  if (!a.noise_sample.empty()) {
    noise_sample = read_atlas(a.noise_sample);
    if (noise_sample.width() != s.width() || noise_sample.height() != s.height() || noise_sample.radius() != s.radius())
      throw InputError(a.noise_sample, "--noise-sample",
                       "is " + std::to_string(noise_sample.width()) + "x" + std::to_string(noise_sample.height()) +
                           " points, R = " + std::to_string(noise_sample.radius()) + ", but " + a.sample + " is " +
                           std::to_string(s.width()) + "x" + std::to_string(s.height()) +
                           " points, R = " + std::to_string(s.radius()) + ": the noise floor needs the same geometry");
  }
  const Context ctx = Context::from_env(true);  // profiling: device time per launch
  // The roofline's bandwidth: the faster of the 256 MiB probe and a copy of the NMF's own working
  // set (one channel's entry array), which may stay in the last-level cache between updates.
  // Both probes run before and after the timings and the roofline takes the larger of each: one
  // probe that a busy moment slowed would lower the roofline and inflate every fraction of it.
  const std::size_t working_set = s.valid_entries() * sizeof(float);
  struct Probe {
    PeakResult peak;
    double copy_ws = 0;
  };
  const auto probe = [&] {
    Probe p{a.quick ? measure_peak(ctx, 2, true) : measure_peak(ctx), 0.0};
    p.copy_ws = measure_copy_gbps(ctx, working_set, a.quick ? 2 : 5);
    return p;
  };
  std::vector<Probe> probes{probe()};
  ModelErrors noise;
  if (!a.noise_sample.empty()) noise = evaluate(s, noise_sample);

  std::vector<Row> rows;
  for (int T : a.terms) {
    Row r;
    r.T = T;
    r.timing = time_nmf(ctx, s, T, a.timing_iterations, nmf_loss_from_string(a.loss), a.converge_iterations);
    FitOptions o;
    o.terms = T;
    o.max_iterations = a.iterations;
    o.loss = nmf_loss_from_string(a.loss);
    if (!a.no_fit) {
      ProgressBar bar(fmt::format("fit T={}", T), 1.0, "", a.quiet);
      std::vector<FitTracePoint> trace;
      r.ours = fit_model(ctx, s, o, bar.fn(), &trace);
      r.fit_seconds_per_iteration = fit_seconds_per_iteration(trace);
    }
    if (!a.no_subedit && !a.no_fit) {
      SubEditOptions so;
      so.samples = subedit_samples_for_equal_storage(T, o.knots);
      ProgressBar bar(fmt::format("subedit S={}", so.samples), 1.0, "", a.quiet);
      r.sub = fit_subedit(s, so, bar.fn());
    }
    rows.push_back(std::move(r));
  }

  probes.push_back(probe());
  PeakResult peak = probes[0].peak;
  double copy_256 = 0, copy_ws = 0;
  for (const Probe& p : probes) {
    peak.fma_gflops = std::max(peak.fma_gflops, p.peak.fma_gflops);
    copy_256 = std::max(copy_256, p.peak.copy_gbps);
    copy_ws = std::max(copy_ws, p.copy_ws);
  }
  peak.copy_gbps = std::max(copy_256, copy_ws);

  const std::size_t orig = original_bytes(s);
  if (a.json) {
    nlohmann::json j = {{"benchmark", "nmf"},
                        {"device", ctx.device().device_name},
                        {"peak_gflops", peak.fma_gflops},
                        {"copy_gbps", peak.copy_gbps},
                        {"copy_gbps_256mib", copy_256},
                        {"copy_gbps_working_set", copy_ws},
                        {"working_set_bytes", working_set},
                        {"probes", [&] {
                           nlohmann::json v = nlohmann::json::array();
                           for (const Probe& p : probes)
                             v.push_back({{"peak_gflops", p.peak.fma_gflops},
                                          {"copy_gbps_256mib", p.peak.copy_gbps},
                                          {"copy_gbps_working_set", p.copy_ws}});
                           return v;
                         }()},
                        {"roofline", "max(flops / peak_gflops, bytes / copy_gbps) per iteration"},
                        {"sample", a.sample},
                        {"width", s.width()},
                        {"height", s.height()},
                        {"radius", s.radius()},
                        {"valid_entries", s.valid_entries()},
                        {"original_bytes", orig},
                        {"loss", a.loss},
                        {"flop_count", "12 T per valid window entry per iteration and channel"}};
    if (noise.valid) j["noise_floor"] = err_json(noise);
    for (const Row& r : rows) {
      const NmfBenchmark& t = r.timing;
      const double roof = nmf_roofline_seconds(t, peak.fma_gflops, peak.copy_gbps);
      nlohmann::json row = {{"terms", r.T},
                            {"vector_width", t.vector_width},
                            {"seconds_per_iteration", t.seconds_per_iteration},
                            {"seconds_per_iteration_converged", t.seconds_per_iteration_converged},
                            {"seconds_per_fit_iteration", t.seconds_per_fit_iteration},
                            {"cpu_seconds_per_iteration", t.cpu_seconds_per_iteration},
                            {"converge_iterations", t.converge_iterations},
                            {"subnormal_fraction", t.subnormal_fraction},
                            {"flops_per_iteration", t.flops_per_iteration},
                            {"bytes_per_iteration", t.bytes_per_iteration},
                            {"gflops", t.gflops},
                            {"fraction_of_peak", t.gflops / peak.fma_gflops},
                            {"roofline_seconds", roof},
                            {"fraction_of_roofline", roof / t.seconds_per_iteration},
                            {"fraction_of_roofline_converged", roof / t.seconds_per_iteration_converged},
                            {"device_timed", t.device_timed}};
      if (!a.no_fit) {
        row["fit_seconds"] = r.ours.fit.seconds;
        row["fit_seconds_per_iteration"] = r.fit_seconds_per_iteration;
        row["fit_vs_benchmark"] = r.fit_seconds_per_iteration / t.seconds_per_fit_iteration;
        row["iterations"] = r.ours.fit.iterations;
        row["factored_bytes"] = r.ours.factored_bytes();
        row["ratio"] = double(orig) / double(r.ours.factored_bytes());
        row["ours"] = err_json(r.ours.fit.errors);
      }
      if (!a.no_subedit && !a.no_fit)
        row["subedit"] = {{"samples", r.sub.knot_count()},
                          {"factored_bytes", r.sub.factored_bytes()},
                          {"seconds", r.sub.fit.seconds},
                          {"errors", err_json(r.sub.fit.errors)}};
      j["rows"].push_back(row);
    }
    std::puts(j.dump(2).c_str());
    return;
  }
  fmt::print("device: {} (fp32 peak {:.1f} GFLOP/s, copy {:.1f} GB/s, measured in this run)\n",
             ctx.device().device_name, peak.fma_gflops, peak.copy_gbps);
  fmt::print("sample: {} {}x{} R={}, {} valid entries ({:.1f} MiB); loss {}; flops: 12 T per entry and iteration\n",
             a.sample, s.width(), s.height(), s.radius(), s.valid_entries(), mib(double(orig)), a.loss);
  if (noise.valid)
    fmt::print("noise floor (vs {}): L1 {:.4f}/{:.4f}/{:.4f}  L2 {:.4f}\n", a.noise_sample, noise.l1.min, noise.l1.avg,
               noise.l1.max, noise.l2_global);
  fmt::print("{:>4} {:>9} {:>9} {:>9} {:>8} {:>6} {:>6} {:>8} {:>11} {:>9} {:>6}  {:<22} {:<22}\n", "T", "s/iter",
             "converged", "fit loop", "GFLOP/s", "peak", "roof", "fit s", "iters RGB", "fact MiB", "ratio",
             "ours L1 min/avg/max", "SubEdit L1 min/avg/max");
  for (const Row& r : rows) {
    const auto& e = r.ours.fit.errors.l1;
    const std::string sub = a.no_subedit || a.no_fit ? "-"
                                                     : fmt::format("{:.4f}/{:.4f}/{:.4f}", r.sub.fit.errors.l1.min,
                                                                   r.sub.fit.errors.l1.avg, r.sub.fit.errors.l1.max);
    const double roof = nmf_roofline_seconds(r.timing, peak.fma_gflops, peak.copy_gbps);
    fmt::print(
        "{:>4} {:>9.4f} {:>9.4f} {:>9.4f} {:>8.1f} {:>5.0f}% {:>5.0f}% {:>8.1f} {:>11} {:>9.2f} {:>6.1f}  {:<22} "
        "{:<22}\n",
        r.T, r.timing.seconds_per_iteration, r.timing.seconds_per_iteration_converged,
        r.timing.seconds_per_fit_iteration, r.timing.gflops, 100 * r.timing.gflops / peak.fma_gflops,
        100 * roof / r.timing.seconds_per_iteration, r.ours.fit.seconds,
        fmt::format("{}/{}/{}", r.ours.fit.iterations[0], r.ours.fit.iterations[1], r.ours.fit.iterations[2]),
        mib(double(r.ours.factored_bytes())),
        r.ours.factored_bytes() ? double(orig) / double(r.ours.factored_bytes()) : 0.0,
        a.no_fit ? "-" : fmt::format("{:.4f}/{:.4f}/{:.4f}", e.min, e.avg, e.max), sub);
  }
}

}  // namespace

void add_bench_nmf(CLI::App& bench) {
  auto* cmd = bench.add_subcommand("nmf", "NMF iteration speed, fit time and Table-I errors per term count");
  auto a = std::make_shared<BenchNmfArgs>();
  cmd->add_option("--sample", a->sample, "Sample atlas (.exr)")->required();
  cmd->add_option("--terms", a->terms, "Term counts, comma separated")
      ->delimiter(',')
      ->capture_default_str()
      ->check(CLI::Range(1, kMaxTerms));
  cmd->add_option("--noise-sample", a->noise_sample, "Second acquisition of the same material (other seed)");
  cmd->add_option("--iterations", a->iterations, "Iteration cap of each fit")->capture_default_str();
  cmd->add_option("--timing-iterations", a->timing_iterations, "Timed iterations per T (best counts)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--loss", a->loss, "gkl or residual")
      ->capture_default_str()
      ->check(CLI::IsMember({"gkl", "residual"}));
  cmd->add_option("--converge-iterations", a->converge_iterations,
                  "Fit-loop iterations before the second timing (where a fit spends its time; 0 = skip)")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  cmd->add_flag("--no-subedit", a->no_subedit, "Skip the SubEdit fits");
  cmd->add_flag("--no-fit", a->no_fit, "Timing only: skip the fits and their errors");
  cmd->add_flag("--quick", a->quick, "Quick (less accurate) peak measurement");
  cmd->add_flag("--json", a->json, "Machine-readable results on stdout");
  cmd->add_flag("-q,--quiet", a->quiet, "No progress bars");
  cmd->callback([a] { run_bench_nmf(*a); });
}

}  // namespace lucent::cli
