// `lucent bench ...`: the benchmark subcommands. This file creates `bench` and `bench peak`;
// the others (acquire, nmf, ...) live in cmd_bench_*.cpp and are registered here.
#include <fmt/core.h>

#include <cstdio>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "host_peak.hpp"
#include "lucent/bench.hpp"

namespace lucent::cli {

namespace {
struct PeakArgs {
  bool json = false, quick = false, no_host = false;
  int repeats = 5;
};

void run_peak(const PeakArgs& a) {
  const Context ctx = Context::from_env(true);
  const PeakResult r = measure_peak(ctx, a.repeats, a.quick);
  const double host = a.no_host ? 0.0 : host_fma_gflops(0, a.quick ? 0.1 : 0.5);
  if (a.json) {
    nlohmann::json j = {{"benchmark", "peak"},        {"device", r.device},
                        {"fma_gflops", r.fma_gflops}, {"best_vector_width", r.best_vector_width},
                        {"copy_gbps", r.copy_gbps},   {"copy_mib", r.copy_mib},
                        {"seconds", r.seconds}};
    for (const auto& v : r.variants)
      j["variants"].push_back(
          {{"vector_width", v.vector_width}, {"gflops", v.gflops}, {"gflop_per_launch", v.gflop_per_launch}});
    if (!a.no_host) {
      j["host_fma_gflops"] = host;
      j["device_fraction_of_host"] = host > 0 ? r.fma_gflops / host : 0.0;
    }
    std::puts(j.dump(2).c_str());
    return;
  }
  fmt::print("device: {}\n", r.device);
  fmt::print("{:<28} {:>12}\n", "probe", "result");
  for (const auto& v : r.variants)
    fmt::print("{:<28} {:>8.1f} GFLOP/s\n",
               fmt::format("fp32 FMA, float{}", v.vector_width == 1 ? "" : std::to_string(v.vector_width)), v.gflops);
  fmt::print("{:<28} {:>8.1f} GFLOP/s (float{})\n", "fp32 FMA peak", r.fma_gflops, r.best_vector_width);
  fmt::print("{:<28} {:>8.1f} GB/s ({:.0f} MiB buffers)\n", "copy bandwidth", r.copy_gbps, r.copy_mib);
  if (!a.no_host)
    fmt::print("{:<28} {:>8.1f} GFLOP/s (device reaches {:.0f}% of it)\n", "host C++ FMA loop", host,
               host > 0 ? 100.0 * r.fma_gflops / host : 0.0);
}
}  // namespace

void add_bench_command(CLI::App& app) {
  auto* bench = app.add_subcommand("bench", "Benchmarks (tables for people, --json for scripts)");
  bench->require_subcommand(1);
  auto pa = std::make_shared<PeakArgs>();
  auto* peak = bench->add_subcommand("peak", "fp32 FMA throughput and copy bandwidth of the selected device");
  peak->add_flag("--json", pa->json, "Machine-readable output");
  peak->add_flag("--quick", pa->quick, "Small sizes (seconds, less accurate)");
  peak->add_flag("--no-host", pa->no_host, "Skip the plain C++ host loop");
  peak->add_option("--repeats", pa->repeats, "Timed launches per probe (best counts)")->check(CLI::Range(1, 1000));
  peak->callback([pa] { run_peak(*pa); });
  add_bench_nmf(*bench);
  add_bench_acquire(*bench);
  add_bench_edit(*bench);
  add_bench_render(*bench);
}

}  // namespace lucent::cli
