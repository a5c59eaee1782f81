// `lucent bench acquire`: throughput of the Monte Carlo acquisition on the selected device, as
// real scattering events per second (null collisions and absorptions are not counted) and photons
// per second. A small warm-up acquisition is discarded first: it pays the kernel build and PoCL's
// per-local-size compile.
#include <fmt/core.h>

#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "acquire_cli.hpp"
#include "commands.hpp"

namespace lucent::cli {

namespace {

struct BenchAcquireArgs {
  AcquireOptions o;
  bool json = false;
};

void run_bench_acquire(const BenchAcquireArgs& a) {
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
  auto* cmd = bench.add_subcommand("acquire", "Monte Carlo acquisition throughput (real scattering events/s)");
  add_acquire_options(*cmd, a->o);
  cmd->add_option("--size", a->o.width, "Sample width and height in pixels")->capture_default_str();
  cmd->add_flag("--json", a->json, "Machine-readable output");
  cmd->callback([a] { run_bench_acquire(*a); });
}

}  // namespace lucent::cli
