// `lucent acquire` and `lucent bench acquire` end to end: bad input fails with a message, a
// non-zero exit and no output file; a small acquisition writes an atlas that reads back.
#include <catch2/catch.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "lucent/io.hpp"
#include "support.hpp"

using namespace lucent;

TEST_CASE("acquire: CLI refuses bad input and writes nothing", "[acquire][cli]") {
  test::TempDir t;
  const std::string out = t.file("s.exr");
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {"--material granite --size 4", "known: homogeneous, chessboard, stone, jade, marble"},
      {"--material stone --size 4 --radius 5", "radius"},
      {"--material stone --size 0 --radius 0", "width"},
      {"--material stone --size 4 --radius 1 --photons 0", "photons"},
      {"--material stone --size 4 --radius 1 --photons 2000000000", "photons"},
      {"--material homogeneous --size 4 --radius 1 --sigma-a 0.1,-1,0.1", "sigma_a"},
      {"--material homogeneous --size 4 --radius 1 --sigma-s 1,2", "--sigma-s"},
      {"--material stone --size 4 --radius 1 --sigma-s 1,2,3", "homogeneous only"},
      {"--material stone --size 4 --radius 1 --eta 0.5", "eta"},
      {"--material stone --size 4 --radius 1 --eta 3.5", "eta"},
  };
  for (const Case& c : cases) {
    INFO(c.args);
    const auto r = test::run_cli("acquire " + c.args + " -o '" + out + "'");
    CHECK(r.code != 0);
    CHECK_THAT(r.err, Catch::Contains(c.message));
    CHECK(!std::filesystem::exists(out));
  }
  const auto r = test::run_cli("acquire --material stone --size 4 --radius 1 -o '" + t.file("no/such/dir/s.exr") + "'");
  CHECK(r.code != 0);
  CHECK_THAT(r.err, Catch::Contains("does not exist"));
}

TEST_CASE("acquire: CLI writes a readable atlas and a JSON summary", "[acquire][cli]") {
  test::TempDir t;
  const std::string out = t.file("jade.exr");
  const auto r = test::run_cli(
      "acquire --material jade --size 6 --height 4 --radius 2 --photons 64 --seed 5 --half --json -o '" + out + "'");
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["material"] == "jade");
  CHECK(j["photons"] == 64);
  const double sum = j["reflectance_in_window"].get<double>() + j["reflectance_out_window"].get<double>() +
                     j["transmission"].get<double>() + j["absorption"].get<double>();
  CHECK(sum == Approx(1.0).margin(1e-9));
  CHECK(j["scattering_events_per_second"].get<double>() > 0);
  const Sample s = read_atlas(out);
  CHECK(s.width() == 6);
  CHECK(s.height() == 4);
  CHECK(s.radius() == 2);
  CHECK(s.info.material == "jade");
  CHECK(s.info.seed == 5);
  CHECK(s.info.reflectance_in_window == Approx(j["reflectance_in_window"].get<double>()).epsilon(1e-6));
  double albedo = 0;
  for (int p = 0; p < s.points(); ++p) albedo += s.window_albedo(1, p);
  CHECK(albedo > 0);
}

TEST_CASE("acquire: bench acquire reports real scattering events per second", "[acquire][cli]") {
  const auto r = test::run_cli("bench acquire --size 6 --radius 2 --photons 64 --json");
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["benchmark"] == "acquire");
  CHECK(j["scattering_events_per_second"].get<double>() > 0);
  CHECK(j["photons_per_second"].get<double>() > 0);
  CHECK(!j["device"].get<std::string>().empty());
  const auto table = test::run_cli("bench acquire --size 6 --radius 2 --photons 64");
  CHECK(table.code == 0);
  CHECK_THAT(table.out, Catch::Contains("real scattering events per second"));
}
