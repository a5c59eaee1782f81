// `lucent fit`, `lucent eval` and `lucent bench nmf` end to end on tiny atlases: outputs, JSON,
// and the bad-input paths (exit code, message naming the file, no half-written output).
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "fit_support.hpp"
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
}
