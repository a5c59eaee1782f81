// Tests of the sample atlas: exact float and half-precision round trips, the tile layout, header
// facts, and every validation rule of the reader (truncation, NaN, kind, version, sizes,
// negatives, invalid entries), plus the atomic write.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <limits>

#include "io/exr_file.hpp"
#include "io_support.hpp"
#include "lucent/io.hpp"
#include "support.hpp"

using namespace lucent;
using Catch::Matchers::Contains;
using lucent::test::input_error;
using lucent::test::list_dir;
using lucent::test::make_sample;
using lucent::test::TempDir;

namespace {

void check_info_equal(const AcquisitionInfo& a, const AcquisitionInfo& b) {
  CHECK(a.material == b.material);
  CHECK(a.photons == b.photons);
  CHECK(a.seed == b.seed);
  CHECK(a.thickness_mm == b.thickness_mm);
  CHECK(a.reflectance_in_window == b.reflectance_in_window);
  CHECK(a.reflectance_out_window == b.reflectance_out_window);
  CHECK(a.transmission == b.transmission);
  CHECK(a.absorption == b.absorption);
  CHECK(a.device == b.device);
}

/// A valid atlas read back as raw planes + attributes, to be damaged by a test and rewritten.
exr::Image raw_atlas(const std::string& f, const Sample& s) {
  write_atlas(f, s);
  return exr::Reader(f).read_image({"R", "G", "B"});
}

}  // namespace

TEST_CASE("io: atlas round trip with float pixels is exact, header facts included") {
  TempDir dir;
  const Sample s = make_sample(7, 5, 3, 0.25);
  const std::string f = dir.file("s.exr");
  write_atlas(f, s);
  std::vector<std::string> warnings;
  const Sample b = read_atlas(f, &warnings);
  CHECK(warnings.empty());
  CHECK(b.width() == 7);
  CHECK(b.height() == 5);
  CHECK(b.radius() == 3);
  CHECK(b.pitch_mm() == 0.25);
  CHECK(b.data() == s.data());
  check_info_equal(b.info, s.info);

  const AtlasHeader h = read_atlas_header(f);
  CHECK(h.format_version == 1);
  CHECK(h.image_width == 7 * 7);
  CHECK(h.image_height == 5 * 7);
  CHECK(h.pixels == PixelType::Float);
  check_info_equal(h.info, s.info);
  const ExrHeader eh = read_exr_header(f);
  CHECK(std::get<std::string>(eh.attributes.at("lucent.kind")) == "sample");
  CHECK(std::get<int>(eh.attributes.at("lucent.format_version")) == 1);
  CHECK(std::get<std::string>(eh.attributes.at("lucent.seed")) == "18446744073709551557");
}

TEST_CASE("io: atlas round trip with half pixels is within half precision") {
  TempDir dir;
  const Sample s = make_sample(6, 4, 2, 0.1);
  const std::string f = dir.file("h.exr");
  write_atlas(f, s, {PixelType::Half});
  CHECK(read_atlas_header(f).pixels == PixelType::Half);
  const Sample b = read_atlas(f);
  bool exact = true;
  for (std::size_t j = 0; j < s.data().size(); ++j) {
    const float a = s.data()[j], r = b.data()[j];
    // Half: 11 significant bits (relative rounding error <= 2^-11); below 2^-14 the spacing is
    // a fixed 2^-24, so the absolute error there is <= 2^-25.
    REQUIRE(std::fabs(a - r) <= std::max(std::fabs(a) * 0x1p-11f, 0x1p-25f));
    exact = exact && a == r;
  }
  CHECK_FALSE(exact);  // it really was stored as half
  write_atlas(dir.file("f.exr"), s);
  CHECK(std::filesystem::file_size(f) < std::filesystem::file_size(dir.file("f.exr")));
}

TEST_CASE("io: atlas tile of point (x,y) holds offset (dx,dy) at tile pixel (dx+R, dy+R)") {
  TempDir dir;
  Sample s(3, 2, 1, 1.0);                                   // tiles of 3x3, image 9x6
  s.at(0, s.point(2, 1), s.window().index(-1, 0)) = 5.0f;   // exit (1, 1): valid
  s.at(1, s.point(0, 0), s.window().index(1, 1)) = 7.0f;    // exit (1, 1): valid
  s.at(2, s.point(0, 0), s.window().index(-1, -1)) = 9.0f;  // exit (-1, -1): invalid, written as 0
  const std::string f = dir.file("l.exr");
  write_atlas(f, s);
  const exr::Image img = exr::Reader(f).read_image({"R", "G", "B"});
  REQUIRE(img.width == 9);
  REQUIRE(img.height == 6);
  auto px = [&](const char* c, int X, int Y) { return img.planes.at(c)[static_cast<std::size_t>(Y) * 9 + X]; };
  CHECK(px("R", 2 * 3 + 0, 1 * 3 + 1) == 5.0f);
  CHECK(px("G", 0 * 3 + 2, 0 * 3 + 2) == 7.0f);
  CHECK(px("B", 0, 0) == 0.0f);
  double sum = 0;
  for (const auto& [name, plane] : img.planes)
    for (float v : plane) sum += v;
  CHECK(sum == 12.0);
}

TEST_CASE("io: truncated atlas gives an InputError naming the file") {
  TempDir dir;
  const std::string f = dir.file("cut.exr");
  write_atlas(f, make_sample(8, 8, 3, 0.5));
  std::filesystem::resize_file(f, std::filesystem::file_size(f) / 2);
  CHECK_THAT(input_error([&] { read_atlas(f); }), Contains(f));
  std::filesystem::resize_file(f, 100);  // cuts into the header itself
  CHECK_THAT(input_error([&] { read_atlas(f); }), Contains(f));
}

TEST_CASE("io: NaN or Inf in an atlas names the point, offset and channel") {
  TempDir dir;
  const std::string f = dir.file("nan.exr");
  exr::Image img = raw_atlas(f, make_sample(4, 3, 2, 1.0));
  const int S = 5;  // point (2, 1), offset (1, -1) -> pixel (2*5+3, 1*5+1); exit (3, 0) is valid
  const std::size_t at = static_cast<std::size_t>(1 * S + 1) * img.width + (2 * S + 3);
  img.planes["G"][at] = std::nanf("");
  exr::write_image(f, img);
  CHECK_THAT(input_error([&] { read_atlas(f); }),
             Contains(f) && Contains("point (2, 1) offset (1, -1) channel G") && Contains("NaN"));
  img.planes["G"][at] = 1.0f;
  img.planes["B"][0 + 2 * img.width + 2] = -std::numeric_limits<float>::infinity();  // point (0,0) offset (0,0)
  exr::write_image(f, img);
  CHECK_THAT(input_error([&] { read_atlas(f); }), Contains("point (0, 0) offset (0, 0) channel B: value is -Inf"));
}

TEST_CASE("io: atlas of the wrong kind or version is refused") {
  TempDir dir;
  const std::string f = dir.file("k.exr");
  exr::Image img = raw_atlas(f, make_sample(2, 2, 1, 1.0));
  img.attributes["lucent.kind"] = std::string("model");
  exr::write_image(f, img);
  CHECK_THAT(input_error([&] { read_atlas(f); }),
             Contains(f) && Contains("\"model\"") && Contains("not a sample atlas"));
  img.attributes.erase("lucent.kind");
  exr::write_image(f, img);
  CHECK_THAT(input_error([&] { read_atlas(f); }), Contains("lucent.kind"));
  img.attributes["lucent.kind"] = std::string("sample");
  img.attributes["lucent.format_version"] = 2;
  exr::write_image(f, img);
  CHECK_THAT(input_error([&] { read_atlas(f); }), Contains("lucent.format_version") && Contains("version 2"));
  img.attributes["lucent.format_version"] = std::string("1");
  exr::write_image(f, img);
  CHECK_THAT(input_error([&] { read_atlas(f); }), Contains("lucent.format_version") && Contains("integer"));
}

TEST_CASE("io: atlas whose image size disagrees with W, H, R names both sizes") {
  TempDir dir;
  const std::string f = dir.file("z.exr");
  exr::Image img = raw_atlas(f, make_sample(3, 2, 1, 1.0));  // 9 x 6 pixels
  img.attributes["lucent.radius"] = 2;                       // would need 15 x 10
  exr::write_image(f, img);
  CHECK_THAT(input_error([&] { read_atlas(f); }), Contains(f) && Contains("9x6") && Contains("15x10"));
  img.attributes["lucent.radius"] = 1;
  img.attributes["lucent.pitch_mm"] = -1.0;
  exr::write_image(f, img);
  CHECK_THAT(input_error([&] { read_atlas(f); }), Contains("lucent.pitch_mm"));
  img.attributes["lucent.pitch_mm"] = 0.5f;  // float instead of double is fine (other tools)
  img.planes.erase("B");
  exr::write_image(f, img);
  CHECK_THAT(input_error([&] { read_atlas(f); }), Contains("missing channel(s) B"));
}

TEST_CASE("io: negative atlas values are clamped with one counted warning, or refused") {
  TempDir dir;
  const std::string f = dir.file("neg.exr");
  exr::Image img = raw_atlas(f, make_sample(3, 3, 1, 1.0));
  img.planes["R"][static_cast<std::size_t>(4) * 9 + 4] = -0.25f;  // point (1,1) offset (0,0)
  img.planes["G"][static_cast<std::size_t>(4) * 9 + 5] = -1.0f;   // point (1,1) offset (1,0)
  exr::write_image(f, img);
  std::vector<std::string> warnings;
  const Sample s = read_atlas(f, &warnings);
  REQUIRE(warnings.size() == 1);
  CHECK_THAT(warnings[0],
             Contains(f) && Contains("2 negative values clamped") && Contains("point (1, 1) offset (0, 0) channel R"));
  CHECK(s.at(0, s.point(1, 1), s.window().index(0, 0)) == 0.0f);
  CHECK(s.at(1, s.point(1, 1), s.window().index(1, 0)) == 0.0f);
  CHECK_THAT(input_error([&] { read_atlas(f, nullptr, {NegativePolicy::Refuse}); }),
             Contains("point (1, 1) offset (0, 0) channel R") && Contains("refused"));
}

TEST_CASE("io: non-zero invalid atlas entries are read as 0 with a warning") {
  TempDir dir;
  const std::string f = dir.file("inv.exr");
  const Sample ref = make_sample(2, 2, 1, 1.0);
  exr::Image img = raw_atlas(f, ref);
  img.planes["R"][0] = 3.0f;           // point (0,0) offset (-1,-1): outside the sample
  img.planes["B"][1] = std::nanf("");  // point (0,0) offset (0,-1): outside too, not data
  exr::write_image(f, img);
  std::vector<std::string> warnings;
  const Sample s = read_atlas(f, &warnings);
  CHECK(s.data() == ref.data());
  REQUIRE(warnings.size() == 1);
  CHECK_THAT(warnings[0], Contains("2 invalid window entries") && Contains("point (0, 0) offset (-1, -1) channel R"));
}

TEST_CASE("io: failed atlas writes leave no file and no temp file behind") {
  TempDir dir;
  SECTION("missing folder") {
    const std::string f = dir.file("missing/s.exr");
    CHECK_THAT(input_error([&] { write_atlas(f, make_sample(2, 2, 1, 1.0)); }), Contains(f));
    CHECK(list_dir(dir.path()).empty());
  }
  SECTION("NaN in the sample, discovered after the first tile rows are written") {
    Sample s = make_sample(3, 4, 1, 1.0);
    s.at(2, s.point(1, 3), s.window().index(0, -1)) = std::nanf("");
    const std::string f = dir.file("s.exr");
    CHECK_THAT(input_error([&] { write_atlas(f, s); }),
               Contains(f) && Contains("point (1, 3) offset (0, -1) channel B") && Contains("NaN"));
    CHECK(list_dir(dir.path()).empty());
  }
  SECTION("half overflow keeps an existing atlas intact") {
    const std::string f = dir.file("s.exr");
    const Sample good = make_sample(3, 3, 1, 1.0);
    write_atlas(f, good);
    Sample big = good;
    big.at(0, 8, 0) = 1e6f;
    CHECK_THAT(input_error([&] { write_atlas(f, big, {PixelType::Half}); }),
               Contains(f) && Contains("point (2, 2) offset (-1, -1) channel R") && Contains("half"));
    CHECK(list_dir(dir.path()) == std::vector<std::string>{"s.exr"});
    CHECK(read_atlas(f).data() == good.data());
  }
}
