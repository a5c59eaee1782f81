// Tests of the shared EXR helpers (src/io/exr_file): named planes and attributes round trip,
// atomic writing, reader failures, the NaN/Inf/negative checks.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "io/exr_file.hpp"
#include "io_support.hpp"
#include "support.hpp"

using namespace lucent;
using Catch::Matchers::Contains;
using lucent::test::input_error;
using lucent::test::list_dir;
using lucent::test::TempDir;

TEST_CASE("io: exr image round trip keeps layered planes and every attribute type") {
  TempDir dir;
  exr::Image img;
  img.width = 5;
  img.height = 3;
  for (const char* name : {"iso.0.R", "iso.0.G", "F.1.B"}) {
    auto& p = img.planes[name];
    for (int j = 0; j < 15; ++j) p.push_back(static_cast<float>(j) * 0.25f + static_cast<float>(name[0]));
  }
  img.attributes = {{"lucent.kind", std::string("model")},
                    {"lucent.terms", 16},
                    {"lucent.pitch_mm", 0.125},
                    {"lucent.eps", 1e-16f},
                    {"lucent.knots", std::vector<float>{0, 1, 2.5f, 4}}};
  const std::string f = dir.file("m.exr");
  exr::write_image(f, img);
  CHECK(list_dir(dir.path()) == std::vector<std::string>{"m.exr"});

  exr::Reader r(f);
  CHECK(r.width() == 5);
  CHECK(r.height() == 3);
  CHECK(r.header().compression == "zip");
  CHECK(r.channel_type("iso.0.G") == "float");
  CHECK(r.string_attr("lucent.kind") == "model");
  CHECK(r.int_attr("lucent.terms") == 16);
  CHECK(r.double_attr("lucent.pitch_mm") == 0.125);
  CHECK(r.double_attr("lucent.eps") == static_cast<double>(1e-16f));
  CHECK(r.floats_attr("lucent.knots") == std::vector<float>{0, 1, 2.5f, 4});
  CHECK(r.int_attr("lucent.missing", 3) == 3);
  CHECK_THAT(input_error([&] { r.int_attr("lucent.pitch_mm"); }),
             Contains(f) && Contains("lucent.pitch_mm") && Contains("integer"));
  CHECK_THAT(input_error([&] { r.string_attr("lucent.nothing"); }), Contains("lucent.nothing") && Contains("missing"));
  const exr::Image back = r.read_image({"iso.0.R", "iso.0.G", "F.1.B"});
  CHECK(back.planes == img.planes);
  CHECK_THAT(input_error([&] { r.require_channels({"H.0.R", "iso.0.R"}); }), Contains("H.0.R") && Contains("iso.0.G"));
}

TEST_CASE("io: exr writer abandoned before commit leaves no file and no temp file") {
  TempDir dir;
  const std::string f = dir.file("x.exr");
  std::vector<float> row(8, 1.0f);
  {
    exr::Writer w(f, 8, 4, {"Y"}, PixelType::Float, {});
    w.write_rows(1, {row.data()});
    CHECK(list_dir(dir.path()).size() == 1);  // the temp file
    CHECK_THAT(list_dir(dir.path())[0], Contains("x.exr.tmp-"));
  }
  CHECK(list_dir(dir.path()).empty());
}

TEST_CASE("io: exr writer refuses values beyond half range and keeps the old file") {
  TempDir dir;
  const std::string f = dir.file("h.exr");
  exr::Image ok{2, 1, {{"Y", {1.0f, 2.0f}}}, {}};
  exr::write_image(f, ok, PixelType::Half);
  exr::Image big{2, 1, {{"Y", {1.0f, 70000.0f}}}, {}};
  CHECK_THAT(input_error([&] { exr::write_image(f, big, PixelType::Half); }),
             Contains(f) && Contains("pixel (1, 0)") && Contains("half"));
  CHECK(list_dir(dir.path()) == std::vector<std::string>{"h.exr"});
  CHECK(exr::Reader(f).read_image({"Y"}).planes.at("Y") == std::vector<float>{1.0f, 2.0f});
}

TEST_CASE("io: exr writer into a missing folder fails naming the file") {
  TempDir dir;
  const std::string f = dir.file("no/such/dir/x.exr");
  exr::Image img{1, 1, {{"Y", {1.0f}}}, {}};
  CHECK_THAT(input_error([&] { exr::write_image(f, img); }), Contains(f));
  CHECK(list_dir(dir.path()).empty());
}

TEST_CASE("io: exr reader names a missing, non-EXR or truncated file") {
  TempDir dir;
  CHECK_THAT(input_error([&] { exr::Reader r(dir.file("none.exr")); }),
             Contains("none.exr") && Contains("no such file"));
  const std::string txt = dir.file("text.exr");
  std::ofstream(txt) << "not an image at all, just some text";
  CHECK_THAT(input_error([&] { exr::Reader r(txt); }), Contains(txt) && Contains("OpenEXR"));

  exr::Image img{64, 64, {}, {}};
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(0, 1);
  for (const char* c : {"R", "G", "B"})
    for (int j = 0; j < 64 * 64; ++j) img.planes[c].push_back(u(rng));
  const std::string f = dir.file("cut.exr");
  exr::write_image(f, img);
  std::filesystem::resize_file(f, std::filesystem::file_size(f) / 2);
  CHECK_THAT(input_error([&] {
               exr::Reader r(f);
               r.read_image({"R", "G", "B"});
             }),
             Contains(f));
}

TEST_CASE("io: check_values names the first NaN or Inf and clamps or refuses negatives") {
  std::vector<float> v{1, 2, 3, -0.5f, 4, -1, 5, 6};  // 4 x 2, first row is image row 10
  exr::ValueCheck acc;
  exr::check_values(acc, "f.exr", "G", v.data(), 4, 2, 10, NegativePolicy::Clamp);
  CHECK(acc.negatives == 2);
  CHECK(v[3] == 0.0f);
  CHECK(v[5] == 0.0f);
  CHECK_THAT(acc.warning("f.exr"),
             Contains("2 negative values") && Contains("pixel (3, 10) channel G") && Contains("-0.5"));

  std::vector<float> n{1, -2, std::numeric_limits<float>::quiet_NaN(), 1};
  exr::ValueCheck acc2;
  CHECK_THAT(input_error([&] { exr::check_values(acc2, "f.exr", "B", n.data(), 2, 2, 0, NegativePolicy::Clamp); }),
             Contains("f.exr: pixel (0, 1) channel B: value is NaN"));
  std::vector<float> inf{std::numeric_limits<float>::infinity()};
  CHECK_THAT(input_error([&] { exr::check_values(acc2, "f.exr", "R", inf.data(), 1, 1, 3, NegativePolicy::Clamp); }),
             Contains("pixel (0, 3) channel R: value is +Inf"));
  std::vector<float> neg{1, -2};
  CHECK_THAT(input_error([&] { exr::check_values(acc2, "f.exr", "R", neg.data(), 2, 1, 0, NegativePolicy::Refuse); }),
             Contains("pixel (1, 0) channel R") && Contains("refused"));
}
