// Pictures: PNG round trips (16-bit exact, 8-bit within a step, sRGB), malformed PNG files, plain
// EXR images, colour maps, and the drawing helpers (text, colour bars, plots) draw something.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "io/io_support.hpp"
#include "lucent/image.hpp"
#include "support.hpp"

using namespace lucent;

namespace {
Image ramp(int w, int h, int c) {
  Image im(w, h, c);
  for (std::size_t k = 0; k < im.data.size(); ++k) im.data[k] = static_cast<float>((k * 7919) % 65536) / 65535.0f;
  return im;
}
std::size_t inked(const Image& im, Color bg = {1, 1, 1}) {
  std::size_t n = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const Color c = im.rgb(x, y);
      n += (std::fabs(c.r - bg.r) + std::fabs(c.g - bg.g) + std::fabs(c.b - bg.b)) > 0.1f;
    }
  return n;
}
}  // namespace

TEST_CASE("image: 16-bit PNG round trip is exact for every channel count", "[image][png]") {
  test::TempDir dir;
  for (int c = 1; c <= 4; ++c) {
    const Image im = ramp(13, 7, c);
    write_png(dir.file("a.png"), im, {16, false});
    const Image back = read_png(dir.file("a.png"));
    REQUIRE(back.channels == c);
    REQUIRE(back.width == 13);
    REQUIRE(back.height == 7);
    for (std::size_t k = 0; k < im.data.size(); ++k) REQUIRE(back.data[k] == Approx(im.data[k]).margin(1e-9));
  }
}

TEST_CASE("image: 8-bit sRGB PNG is within one step after decoding", "[image][png]") {
  test::TempDir dir;
  const Image im = ramp(16, 4, 3);
  write_png(dir.file("a.png"), im);  // 8 bit, sRGB
  PngReadOptions o;
  o.decode_srgb = true;
  const Image back = read_png(dir.file("a.png"), o);
  for (std::size_t k = 0; k < im.data.size(); ++k) {
    const float e = srgb_encode(im.data[k]), b = srgb_encode(back.data[k]);
    REQUIRE(std::fabs(e - b) <= 0.5f / 255.0f + 1e-6f);
  }
  CHECK(srgb_decode(srgb_encode(0.2f)) == Approx(0.2f).epsilon(1e-5));
}

TEST_CASE("image: malformed PNG files give errors naming the file", "[image][png]") {
  test::TempDir dir;
  write_png(dir.file("good.png"), ramp(64, 64, 3), {16, false});
  const std::string good = test::read_text(dir.file("good.png"));
  auto put = [&](const std::string& name, const std::string& bytes) {
    std::ofstream(dir.file(name), std::ios::binary) << bytes;
    return dir.file(name);
  };
  const std::string cases[][2] = {
      {"empty.png", ""},
      {"text.png", "not a png at all"},
      {"trunc.png", good.substr(0, good.size() / 2)},
      {"header.png", good.substr(0, 20)},
  };
  for (const auto& c : cases) {
    const std::string path = put(c[0], c[1]);
    const std::string msg = test::input_error([&] { read_png(path); });
    INFO(c[0] << ": " << msg);
    CHECK(msg.find(path) == 0);
  }
  CHECK(test::input_error([&] { read_png(dir.file("missing.png")); }).find("no such file") != std::string::npos);
  CHECK(test::input_error([&] { read_png(dir.path().string()); }).find("not a regular file") != std::string::npos);
  // A file claiming more pixels than the limit is refused before its rows are read.
  PngReadOptions small;
  small.max_pixels = 1000;
  CHECK(test::input_error([&] { read_png(dir.file("good.png"), small); }).find("claims 64x64 pixels") !=
        std::string::npos);
  // A corrupt byte in the compressed data.
  std::string bad = good;
  for (std::size_t k = 60; k < bad.size() - 20; k += 97) bad[k] = static_cast<char>(bad[k] ^ 0x5a);
  const std::string corrupt = put("corrupt.png", bad);
  CHECK(test::input_error([&] { read_png(corrupt); }).find(corrupt) == 0);
}

TEST_CASE("image: plain EXR images round trip exactly and refuse NaN", "[image][exr]") {
  test::TempDir dir;
  for (int c : {1, 3, 4}) {
    Image im = ramp(9, 5, c);
    im.data[3] = 1234.5f;
    write_exr_image(dir.file("a.exr"), im, {{"lucent.scale", 2.5}});
    Attributes attrs;
    const Image back = read_exr_image(dir.file("a.exr"), &attrs);
    REQUIRE(back.channels == c);
    CHECK(back.data == im.data);
    CHECK(std::get<double>(attrs.at("lucent.scale")) == 2.5);
  }
  Image nan = ramp(4, 4, 3);
  nan.data[5] = NAN;
  CHECK(test::input_error([&] { write_exr_image(dir.file("n.exr"), nan); }).find("pixel (1, 0) channel B") !=
        std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir.file("n.exr")));
}

TEST_CASE("image: colour maps run from their documented ends", "[image][color]") {
  const Color v0 = color_at(ColorMap::Viridis, 0), v1 = color_at(ColorMap::Viridis, 1);
  CHECK(v0.b > v0.g);  // dark blue-purple
  CHECK(v1.r > 0.9f);  // yellow
  CHECK(v1.g > 0.85f);
  const Color mid = color_at(ColorMap::Diverging, 0.5);
  CHECK(std::fabs(mid.r - mid.b) < 0.01f);
  CHECK(color_at(ColorMap::Magma, NAN).r == 0);
  CHECK(color_map_from_string("magma") == ColorMap::Magma);
  CHECK_THROWS_AS(color_map_from_string("jet"), InputError);
  // Log colorize: a decade apart maps half way between 1e-2 and 1.
  const float v[3] = {1e-2f, 1e-1f, 1.0f};
  const Image c = colorize(v, 3, 1, ColorMap::Gray, 1e-2, 1, true);
  CHECK(c.at(0, 0) == Approx(0).margin(1e-6));
  CHECK(c.at(1, 0) == Approx(0.5).margin(1e-6));
  CHECK(c.at(2, 0) == Approx(1).margin(1e-6));
}

TEST_CASE("image: text, colour bars, stacks and plots draw where they should", "[image][draw]") {
  Image im(60, 12, 3, 1.0f);
  draw_text(im, 1, 1, "F.0 H.1", {0, 0, 0});
  CHECK(inked(im) > 40);
  CHECK(text_width("abc") == 18);
  CHECK(text_height("a\nb", 2) == 32);
  const Image bar = colorbar(120, ColorMap::Viridis, 1e-3, 1, true, "R_d");
  CHECK(bar.height == 120);
  CHECK(inked(bar) > 500);
  const Image sheet = grid({im, im, im}, 2, 3);
  CHECK(sheet.width == 2 * 60 + 3);
  CHECK(sheet.height == 2 * 12 + 3);
  CHECK(hstack({im, bar}).width == 60 + 4 + bar.width);
  CHECK(upscale(im, 3).width == 180);
  PlotSeries s{"error", {1, 2, 4, 8}, {0.5, 0.2, 0.1, 0.05}};
  PlotOptions o;
  o.log_x = o.log_y = true;
  o.title = "term count";
  const Image p = plot({s}, o);
  CHECK(p.width == 640);
  CHECK(inked(p) > 1000);
}
