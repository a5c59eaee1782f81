// End-to-end tests of `lucent devices` and `lucent bench peak` through the real binary.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "support.hpp"

using lucent::test::run_cli;

TEST_CASE("cli: devices lists the device and marks the selected one") {
  const auto r = run_cli("devices");
  REQUIRE(r.code == 0);
  CHECK_THAT(r.out, Catch::Contains("selected:"));
  const auto j = run_cli("devices --json");
  REQUIRE(j.code == 0);
  const auto doc = nlohmann::json::parse(j.out);
  REQUIRE(doc["devices"].size() >= 1);
  int selected = 0;
  for (const auto& d : doc["devices"]) selected += d["selected"].get<bool>() ? 1 : 0;
  CHECK(selected == 1);
}

TEST_CASE("cli: LUCENT_DEVICE that matches nothing exits non-zero and lists devices") {
  const auto r = run_cli("devices", "LUCENT_DEVICE=nonexistent");
  CHECK(r.code != 0);
  CHECK_THAT(r.err, Catch::Contains("nonexistent") && Catch::Contains("available devices"));
  CHECK(r.out.empty());
}

TEST_CASE("cli: bench peak --json reports GFLOP/s and GB/s") {
  const auto r = run_cli("bench peak --quick --repeats 1 --json");
  REQUIRE(r.code == 0);
  const auto doc = nlohmann::json::parse(r.out);
  CHECK(doc["fma_gflops"].get<double>() > 0);
  CHECK(doc["copy_gbps"].get<double>() > 0);
  CHECK(doc["host_fma_gflops"].get<double>() > 0);
}

TEST_CASE("cli: bench peak --quick probes a sixteenth of the full work, and copies past the caches") {
  // Regression: the quick probe's launches were 1/256 of the full ones (~0.1 ms on a CPU) and read
  // half the FMA peak; its 4 MiB copy stayed in the cache. Sizes, not times: no timing in tests.
  const auto quick = nlohmann::json::parse(run_cli("bench peak --quick --repeats 1 --no-host --json").out);
  const auto full = nlohmann::json::parse(run_cli("bench peak --repeats 1 --no-host --json").out);
  REQUIRE(quick["variants"].size() == full["variants"].size());
  for (std::size_t i = 0; i < quick["variants"].size(); ++i) {
    const double q = quick["variants"][i]["gflop_per_launch"].get<double>();
    const double f = full["variants"][i]["gflop_per_launch"].get<double>();
    CHECK(q > 0);
    CHECK(q == Approx(f / 16).epsilon(1e-9));
  }
  CHECK(quick["copy_mib"].get<double>() >= 64);
  CHECK(full["copy_mib"].get<double>() >= 256);
}

TEST_CASE("cli: unknown subcommand and no subcommand fail") {
  CHECK(run_cli("no-such-command").code != 0);
  CHECK(run_cli("").code != 0);
}
