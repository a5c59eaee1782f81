// `lucent bench acquire`: throughput of the Monte Carlo acquisition on the selected device, as
// real scattering events per second (null collisions and absorptions are not counted) and photons
// per second; with --method diffusion, time per entry point and channel, CG iterations, modelled
// memory traffic against the copy bandwidth measured in the same run, and peak memory. A small
// warm-up acquisition is discarded first: it pays the kernel build and PoCL's per-local-size
// compile.
#include <fmt/core.h>

#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "acquire_cli.hpp"
#include "commands.hpp"
#include "host_peak.hpp"
#include "lucent/bench.hpp"

namespace lucent::cli {

namespace {

struct BenchAcquireArgs {
  AcquireOptions o;
  std::string method = "monte-carlo", source = "line";
  bool json = false, quick_peak = false;
};

void run_bench_diffusion(const BenchAcquireArgs& a) {
  Context ctx = Context::from_env();
  const PeakResult peak = measure_peak(ctx, 3, a.quick_peak);
  AcquireOptions warm = a.o;
  warm.width = warm.height = 4;
  warm.radius = 1;
  acquire(ctx, warm);

  AcquireStats st;
  const Sample s = acquire(ctx, a.o, {}, &st);
  const AcquireStats::Solver& v = st.solver;
  const double per_solve = v.solves ? st.seconds / static_cast<double>(v.solves) : 0.0;
  const double gbps = v.solver_seconds > 0 ? v.bytes_moved / v.solver_seconds * 1e-9 : 0.0;
  const double rss = double(peak_rss_bytes()) / 1048576.0;
  if (a.json) {
    nlohmann::json j = acquisition_json(a.o, s, st);
    j["benchmark"] = "acquire";
    j["copy_gbps"] = peak.copy_gbps;
    j["fraction_of_copy_bandwidth"] = peak.copy_gbps > 0 ? gbps / peak.copy_gbps : 0.0;
    j["peak_rss_mib"] = rss;
    j["bytes_counted"] = "modelled compulsory loads and stores of the solver kernels (docs/acquisition.md)";
    std::puts(j.dump(2).c_str());
    return;
  }
  fmt::print("device: {} (copy bandwidth {:.1f} GB/s measured)\n", st.device, peak.copy_gbps);
  fmt::print("{:<34} {}\n", "material", s.info.material);
  fmt::print("{:<34} {}x{} points, R = {}, tolerance {:g}, margin {} cells, {} lanes\n", "problem", s.width(),
             s.height(), s.radius(), s.info.tolerance, v.margin, v.lanes);
  fmt::print("{:<34} {:.3f} s ({:.1f} s in the solver, {:.1f} s host setup)\n", "time", st.seconds, v.solver_seconds,
             v.setup_seconds);
  fmt::print("{:<34} {:.2f} ms\n", "per entry point and channel", 1e3 * per_solve);
  fmt::print("{:<34} {}/{:.2f}/{} (min/avg/max), {} unconverged\n", "CG iterations", v.iterations_min, v.iterations_avg,
             v.iterations_max, v.unconverged);
  fmt::print("{:<34} {} cells, {:.1f} MiB device buffers\n", "local domain", v.cells,
             static_cast<double>(v.device_bytes) / (1 << 20));
  fmt::print("{:<34} {:.1f} GB/s = {:.0f}% of copy bandwidth\n", "modelled solver traffic", gbps,
             peak.copy_gbps > 0 ? 100 * gbps / peak.copy_gbps : 0.0);
  fmt::print("{:<34} {:.0f} MiB\n", "peak resident memory", rss);
}

void run_bench_acquire(BenchAcquireArgs a, const CLI::App& cmd) {
  apply_method_options(a.method, a.source, cmd, a.o);
  if (a.o.method == AcquireMethod::Diffusion) return run_bench_diffusion(a);
  Context ctx = Context::from_env();
  AcquireOptions warm = a.o;
  warm.width = warm.height = 2;
  warm.radius = 1;
  warm.photons = 64;
  acquire(ctx, warm);

  AcquireStats st;
  const Sample s = acquire(ctx, a.o, {}, &st);
  const double events_per_s = ratio(st.scattering_events, st.seconds), photons_per_s = ratio(st.photons, st.seconds);
  if (a.json) {
    nlohmann::json j = acquisition_json(a.o, s, st);
    j["benchmark"] = "acquire";
    j["events_counted"] = "real scattering events (no null collisions, no absorptions)";
    std::puts(j.dump(2).c_str());
    return;
  }
  fmt::print("device: {}\n", st.device);
  fmt::print("{:<34} {}\n", "material", s.info.material);
  fmt::print("{:<34} {}x{} points, R = {}, {} photons/point/channel\n", "problem", s.width(), s.height(), s.radius(),
             s.info.photons);
  fmt::print("{:<34} {:.3f} s\n", "time", st.seconds);
  fmt::print("{:<34} {:.4g} ({:.1f} per photon)\n", "real scattering events", static_cast<double>(st.scattering_events),
             ratio(st.scattering_events, static_cast<double>(st.photons)));
  fmt::print("{:<34} {:.4g} ({:.2f} per real event)\n", "null collisions", static_cast<double>(st.null_collisions),
             ratio(st.null_collisions, static_cast<double>(st.scattering_events)));
  fmt::print("{:<34} {:.1f} M/s\n", "real scattering events per second", events_per_s / 1e6);
  fmt::print("{:<34} {:.2f} M/s\n", "photons per second", photons_per_s / 1e6);
}

}  // namespace

void add_bench_acquire(CLI::App& bench) {
  auto a = std::make_shared<BenchAcquireArgs>();
  auto* cmd = bench.add_subcommand("acquire", "Acquisition throughput (Monte Carlo events/s, or diffusion solves)");
  add_acquire_options(*cmd, a->o);
  add_method_options(*cmd, a->method, a->source, a->o);
  cmd->add_option("--size", a->o.width, "Sample width and height in pixels")->capture_default_str();
  cmd->add_flag("--json", a->json, "Machine-readable output");
  cmd->add_flag("--quick-peak", a->quick_peak, "diffusion: quick (less accurate) copy-bandwidth probe");
  cmd->callback([a, cmd] { run_bench_acquire(*a, *cmd); });
}

}  // namespace lucent::cli
