// `lucent fit`, `lucent eval` and `lucent bench nmf` end to end on tiny atlases: outputs, JSON,
// and the bad-input paths (exit code, message naming the file, no half-written output).
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "fit_support.hpp"
#include "lucent/fit.hpp"
#include "lucent/io.hpp"
#include "lucent/model_io.hpp"
#include "support.hpp"

using namespace lucent;

namespace {
std::string q(const std::string& s) {
  return "'" + s + "'";
}
}  // namespace

TEST_CASE("fit: CLI fit and eval on a tiny atlas", "[fit][cli]") {
  test::TempDir dir;
  const std::string sample = dir.file("s.exr"), ours = dir.file("ours.exr"), sub = dir.file("sub.exr");
  write_atlas(sample, test::blocked_sample(10, 8, 2, 4));

  const auto fit = test::run_cli("fit " + q(sample) + " --terms 3 --iterations 20 -o " + q(ours) + " --subedit " +
                                 q(sub) + " --json");
  INFO(fit.err);
  REQUIRE(fit.code == 0);
  const auto j = nlohmann::json::parse(fit.out);
  REQUIRE(j["models"].size() == 2);
  CHECK(j["models"][0]["kind"] == "ours");
  CHECK(j["models"][1]["kind"] == "subedit");
  CHECK(j["models"][0]["factored_bytes"] == j["models"][1]["factored_bytes"]);  // equal storage by default
  CHECK(read_model(ours).terms() == 3);
  CHECK(read_model(sub).kind() == ModelKind::SubEdit);
  // Memory: the sample's bytes (10 x 8 points, R = 2: 25 offsets, 3 channels of floats) and the
  // process's peak in bytes (ru_maxrss is KiB: the peak is far above the tiny sample).
  CHECK(j["sample_bytes"].get<std::size_t>() == std::size_t(10) * 8 * 25 * 3 * sizeof(float));
  CHECK(j["peak_rss_bytes"].get<std::size_t>() > std::size_t(1) << 20);
  CHECK(j["peak_rss_over_sample"].get<double>() ==
        Approx(j["peak_rss_bytes"].get<double>() / j["sample_bytes"].get<double>()));

  const std::string recon = dir.file("recon.exr");
  const auto ev =
      test::run_cli("eval " + q(sample) + " " + q(ours) + " " + q(sub) + " --json --per-channel --recon " + q(recon));
  INFO(ev.err);
  REQUIRE(ev.code == 0);
  const auto e = nlohmann::json::parse(ev.out);
  REQUIRE(e["models"].size() == 2);
  CHECK(e["models"][0]["l1"]["avg"].get<double>() == Approx(j["models"][0]["l1"]["avg"].get<double>()));
  CHECK(e["models"][0]["channels"].size() == 3);
  CHECK(read_atlas(recon).width() == 10);

  const auto table = test::run_cli("eval " + q(sample) + " " + q(ours));
  CHECK(table.code == 0);
  CHECK(table.out.find("L1 min/avg/max") != std::string::npos);

  // Against an independent acquisition (here the sample itself: zero noise floor, so the
  // noise-free estimate equals the plain L2 error); a mismatched one fails before any output.
  const auto ind = test::run_cli("eval " + q(sample) + " " + q(ours) + " --json --independent " + q(sample));
  INFO(ind.err);
  REQUIRE(ind.code == 0);
  const auto ij = nlohmann::json::parse(ind.out)["independent"];
  CHECK(ij["noise_floor"]["l2_global"].get<double>() == 0.0);
  CHECK(ij["models"][0]["l2_noise_free_estimate"].get<double>() == Approx(e["models"][0]["l2_global"].get<double>()));
  const std::string other = dir.file("other.exr"), recon2 = dir.file("recon2.exr");
  write_atlas(other, test::blocked_sample(9, 8, 2, 4));
  const auto bad =
      test::run_cli("eval " + q(sample) + " " + q(ours) + " --independent " + q(other) + " --recon " + q(recon2));
  CHECK(bad.code != 0);
  CHECK(bad.err.find("other.exr") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(recon2));
}

TEST_CASE("fit: CLI refuses bad input without writing anything", "[fit][cli]") {
  test::TempDir dir;
  const std::string sample = dir.file("s.exr"), other = dir.file("other.exr"), out = dir.file("m.exr");
  write_atlas(sample, test::blocked_sample(8, 6, 2, 3));
  write_atlas(other, test::blocked_sample(9, 6, 2, 3));

  SECTION("T out of range") {
    for (const char* t : {"0", "-1", "100000"}) {
      const auto r = test::run_cli("fit " + q(sample) + " --terms " + t + " -o " + q(out));
      CHECK(r.code != 0);
      CHECK(!std::filesystem::exists(out));
    }
  }
  SECTION("all-zero sample") {
    const std::string zero = dir.file("zero.exr");
    write_atlas(zero, Sample(8, 6, 2, 0.5));
    const auto r = test::run_cli("fit " + q(zero) + " --terms 2 -o " + q(out));
    CHECK(r.code != 0);
    CHECK(r.err.find("zero.exr") != std::string::npos);
    CHECK(!std::filesystem::exists(out));
  }
  SECTION("model of another sample size") {
    REQUIRE(test::run_cli("fit " + q(other) + " --terms 2 --iterations 5 -o " + q(out)).code == 0);
    const auto r = test::run_cli("eval " + q(sample) + " " + q(out));
    CHECK(r.code != 0);
    CHECK(r.err.find("m.exr") != std::string::npos);
  }
  SECTION("corrupt model file") {
    std::ofstream(out) << "garbage";
    const auto r = test::run_cli("eval " + q(sample) + " " + q(out));
    CHECK(r.code != 0);
    CHECK(r.err.find("m.exr") != std::string::npos);
  }
  SECTION("an empty option value is an error, not an absent option (was: --subedit '' fitted ours only)") {
    for (const std::string opt : {"--subedit ''", "-o ''", "--independent ''", "--terms ''"}) {
      const auto r = test::run_cli("fit " + q(sample) + " --terms 2 --iterations 5 -o " + q(out) + " " + opt);
      INFO(opt << ": " << r.err);
      CHECK(r.code != 0);
      CHECK(r.err.find("empty") != std::string::npos);
      CHECK(!std::filesystem::exists(out));
    }
  }
  SECTION("a missing output folder is found before fitting") {
    const auto r = test::run_cli("fit " + q(sample) + " --terms 2 -o " + q(dir.file("no/such/dir/m.exr")));
    CHECK(r.code != 0);
  }
}

TEST_CASE("fit: CLI bench nmf reports timing, errors and the noise floor", "[fit][cli]") {
  test::TempDir dir;
  const std::string a = dir.file("a.exr"), b = dir.file("b.exr");
  write_atlas(a, test::blocked_sample(10, 8, 2, 4));
  Sample noisy = test::blocked_sample(10, 8, 2, 4);
  for (float& v : noisy.data()) v *= 1.01f;
  write_atlas(b, noisy);
  const auto r = test::run_cli("bench nmf --sample " + q(a) + " --noise-sample " + q(b) +
                               " --terms 1,2 --iterations 5 --timing-iterations 1 --quick --json");
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(j["rows"].size() == 2);
  CHECK(j["rows"][1]["terms"] == 2);
  CHECK(j["rows"][0]["gflops"].get<double>() > 0);
  CHECK(j["rows"][0]["fraction_of_peak"].get<double>() > 0);
  CHECK(j["rows"][0].contains("subedit"));
  CHECK(j["noise_floor"]["l1"]["avg"].get<double>() == Approx(0.01).epsilon(1e-3));
  // The roofline uses the larger of the probes before and after the timings (a single probe
  // caught in a slow moment inflated every fraction).
  REQUIRE(j["probes"].size() == 2);
  double peak = 0, copy = 0;
  for (const auto& p : j["probes"]) {
    peak = std::max(peak, p["peak_gflops"].get<double>());
    copy = std::max({copy, p["copy_gbps_256mib"].get<double>(), p["copy_gbps_working_set"].get<double>()});
  }
  CHECK(j["peak_gflops"].get<double>() == peak);
  CHECK(j["copy_gbps"].get<double>() == copy);
}

TEST_CASE("fit: noise_free_l2 removes independent noise from the error against a second acquisition") {
  // Truth t, two noisy acquisitions d1, d2 = t + independent noise, a model m = 1.1 t (10% bias).
  lucent::Sample t(24, 24, 4, 0.25);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.3);
  for (int c = 0; c < lucent::kChannels; ++c)
    for (int i = 0; i < t.points(); ++i)
      for (int k = 0; k < t.window_size(); ++k)
        if (t.valid(i, k)) t.at(c, i, k) = static_cast<float>(1.0 + 0.5 * std::sin(0.1 * i + k));
  lucent::Sample d1 = t, d2 = t, m = t;
  for (std::size_t n = 0; n < t.data().size(); ++n) {
    if (t.data()[n] == 0.0f) continue;
    d1.data()[n] += static_cast<float>(noise(rng));
    d2.data()[n] += static_cast<float>(noise(rng));
    m.data()[n] *= 1.1f;
  }
  const double a = lucent::evaluate(d2, m).l2_global, floor = lucent::evaluate(d2, d1).l2_global;
  CHECK(a > 0.2);                                                      // the raw error is dominated by the noise...
  CHECK(lucent::noise_free_l2(a, floor) == Approx(0.1).margin(0.01));  // ...the estimate is not
  CHECK(lucent::noise_free_l2(0.1, 0.2) == 0.0);                       // within the noise
  CHECK(std::isnan(lucent::noise_free_l2(1.0, 2.0)));                  // noise as large as the signal
}

TEST_CASE("fit: kernels not in the caches are compiled by a child process, and the fit only loads them",
          "[fit][cli]") {
  // The compiler's memory (~120 MB that PoCL keeps for the life of a process that compiled) must
  // not share a process with the sample: with empty caches `lucent fit` runs `lucent prepare-fit`
  // first and then builds nothing itself; the model is the same as with warm caches.
  test::TempDir dir, lucent_cache, pocl_cache;
  const std::string sample = dir.file("s.exr");
  write_atlas(sample, test::blocked_sample(11, 7, 2, 8));
  const std::string env = "LUCENT_CACHE_DIR=" + q(lucent_cache.path().string()) +
                          " POCL_CACHE_DIR=" + q(pocl_cache.path().string());
  nlohmann::json j[2];
  for (int run = 0; run < 2; ++run) {
    // --refine 0: one program (nmf.cl) to compile, which keeps the test short.
    const auto r = test::run_cli("fit " + q(sample) + " --terms 2 --refine 0 --iterations 10 -o " +
                                 q(dir.file("m" + std::to_string(run) + ".exr")) + " --json", env);
    INFO(r.err);
    REQUIRE(r.code == 0);
    j[run] = nlohmann::json::parse(r.out);
    CHECK(j[run]["programs"]["built"] == 0);
    CHECK(j[run]["programs"]["from_cache"] == 1);
    CHECK((r.err.find("compiling the fit's kernels") != std::string::npos) == (run == 0));
  }
  CHECK(j[0]["programs"]["kernels_prepared"] == true);
  CHECK(j[1]["programs"]["kernels_prepared"] == false);
  const Model m0 = read_model(dir.file("m0.exr")), m1 = read_model(dir.file("m1.exr"));
  for (int c = 0; c < kChannels; ++c) {
    CHECK(m0.factors(c).F == m1.factors(c).F);
    CHECK(m0.factors(c).H == m1.factors(c).H);
  }
}

TEST_CASE("fit: prepare-fit is internal, checks its options and makes fit_kernels_cached true", "[fit][cli]") {
  CHECK(test::run_cli("--help").out.find("prepare-fit") == std::string::npos);
  for (const std::string bad : {"--width 0 --height 4 --radius 2 --terms 2", "--width 4 --height 4 --radius 2",
                                "--width 4 --height 4 --radius 2 --terms 0", "--width 4 --height 4 --radius 0 --terms 2"}) {
    INFO(bad);
    CHECK(test::run_cli("prepare-fit " + bad).code != 0);
  }
  test::TempDir lucent_cache;
  FitOptions o;
  o.terms = 2;
  o.knots = 3;
  const char* old_env = std::getenv("LUCENT_CACHE_DIR");
  const std::string old_cache = old_env ? old_env : "";
  setenv("LUCENT_CACHE_DIR", lucent_cache.path().string().c_str(), 1);
  // A shape no other test fits, so that this process has not built it either.
  o.refine_iterations = 0;
  const bool before = fit_kernels_cached(test::context(), 13, 3, 2, o);
  const auto r0 = test::run_cli("prepare-fit --width 13 --height 3 --radius 2 --terms 2 --knots 3 --refine 0");
  const bool after = fit_kernels_cached(test::context(), 13, 3, 2, o);
  o.refine_iterations = 4;  // needs nmf_refine.cl too, which --refine 0 did not build
  const bool without_refine_kernel = fit_kernels_cached(test::context(), 13, 3, 2, o);
  const auto r = test::run_cli("prepare-fit --width 13 --height 3 --radius 2 --terms 2 --knots 3 --refine 4");
  const bool with_refine = fit_kernels_cached(test::context(), 13, 3, 2, o);
  o.refine_iterations = 0;
  o.terms = 4;
  const bool other_terms = fit_kernels_cached(test::context(), 13, 3, 2, o);
  old_env ? (void)setenv("LUCENT_CACHE_DIR", old_cache.c_str(), 1) : (void)unsetenv("LUCENT_CACHE_DIR");
  INFO(r0.err << r.err);
  CHECK(r0.code == 0);
  CHECK(r.code == 0);
  CHECK_FALSE(before);
  CHECK(after);
  CHECK_FALSE(without_refine_kernel);
  CHECK(with_refine);
  CHECK_FALSE(other_terms);
  CHECK_THROWS_AS(fit_kernels_cached(test::context(), 0, 3, 2, o), InputError);
}
