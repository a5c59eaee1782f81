// End-to-end tests of `lucent import` and `lucent info` through the real binary: exit codes,
// the summary (text and JSON), the written atlas, and no output file on failure.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "io/exr_file.hpp"
#include "io_support.hpp"
#include "lucent/io.hpp"
#include "support.hpp"

using namespace lucent;
using Catch::Matchers::Contains;
using lucent::test::list_dir;
using lucent::test::make_sample;
using lucent::test::run_cli;
using lucent::test::TempDir;

TEST_CASE("io: lucent import writes an atlas equal to the stack, with a summary") {
  TempDir dir;
  const Sample s = make_sample(4, 3, 1, 0.5);
  write_stack(s, dir.file("stack"));
  const std::string out = dir.file("sample.exr");
  const auto r = run_cli("import '" + dir.file("stack/manifest.json") + "' -o '" + out + "'");
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK_THAT(r.out, Contains("4x3 points") && Contains("radius 1") && Contains("warnings: 0"));
  CHECK(read_atlas(out).data() == s.data());

  const auto h = run_cli("import '" + dir.file("stack/manifest.json") + "' -o '" + out + "' --half --json");
  REQUIRE(h.code == 0);
  const auto j = nlohmann::json::parse(h.out);
  CHECK(j["points"] == 12);
  CHECK(j["radius"] == 1);
  CHECK(j["pixels"] == "half");
  CHECK(j["warnings"].empty());
  CHECK(read_atlas_header(out).pixels == PixelType::Half);

  const auto info = run_cli("info '" + out + "' --json --check");
  REQUIRE(info.code == 0);
  const auto ij = nlohmann::json::parse(info.out);
  CHECK(ij["kind"] == "sample");
  CHECK(ij["sample"]["width"] == 4);
  CHECK(ij["sample"]["valid_entries"] == s.valid_entries());
  CHECK(ij["attributes"]["lucent.material"] == "marble");
  CHECK(ij["check"]["ok"] == true);
  const auto text = run_cli("info '" + out + "'");
  REQUIRE(text.code == 0);
  CHECK_THAT(text.out, Contains("4x3 points") && Contains("lucent.pitch_mm = 0.5"));
}

TEST_CASE("io: failed lucent import exits non-zero and leaves no output file") {
  TempDir dir;
  write_stack(make_sample(3, 3, 1, 1.0), dir.file("stack"));
  // An unwritable output: the import itself succeeds, the write fails.
  const auto w = run_cli("import '" + dir.file("stack/manifest.json") + "' -o '" + dir.file("no/dir/out.exr") + "'");
  CHECK(w.code != 0);
  CHECK_THAT(w.err, Contains("no/dir/out.exr"));
  CHECK(list_dir(dir.path()) == std::vector<std::string>{"stack"});

  const std::string bad = dir.file("stack/light_0004.exr");
  exr::Image img = exr::Reader(bad).read_image({"R", "G", "B"});
  img.planes["B"][2] = std::nanf("");
  exr::write_image(bad, img);
  const auto r = run_cli("import '" + dir.file("stack/manifest.json") + "' -o '" + dir.file("out.exr") + "'");
  CHECK(r.code != 0);
  CHECK_THAT(r.err, Contains("light_0004.exr") && Contains("pixel (2, 0) channel B"));
  CHECK(r.out.empty());
  CHECK(list_dir(dir.path()) == std::vector<std::string>{"stack"});

  const auto i = run_cli("info '" + dir.file("none.exr") + "'");
  CHECK(i.code != 0);
  CHECK_THAT(i.err, Contains("none.exr"));
}
