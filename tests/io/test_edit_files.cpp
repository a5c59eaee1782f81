// The editor's readers against malformed input: texture folders (sidecar JSON, images missing,
// of the wrong size, corrupt, NaN), selection masks (size, range, not an image), and recipes
// (JSON and the command-line syntax). Every failure is an InputError naming the file or entry.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "edit/edit_support.hpp"
#include "lucent/edit.hpp"
#include "lucent/edit_io.hpp"
#include "lucent/error.hpp"
#include "lucent/image.hpp"
#include "support.hpp"

using namespace lucent;
namespace fs = std::filesystem;

namespace {

void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

// A valid folder for a 10 x 8, T = 2 model.
struct Folder {
  test::TempDir t;
  std::string dir = t.path().string();
  TextureSet tex = Editor(test::synthetic_model(10, 8, 3, 2, 1)).export_textures();
  Folder() { write_texture_folder(dir, tex); }
  nlohmann::json sidecar() const { return nlohmann::json::parse(test::read_text(dir + "/textures.json")); }
  void sidecar(const nlohmann::json& j) { write_text(dir + "/textures.json", j.dump()); }
  TextureSet read(const std::string& format = "exr") const { return read_texture_folder(dir, format, 10, 8, 2); }
};

}  // namespace

TEST_CASE("texture folders: EXR exact, PNG within one 16-bit step", "[io][edit]") {
  Folder f;
  const TextureSet exr = f.read("exr"), png = f.read("png");
  CHECK(exr.tolerance_scale == 0);
  CHECK(png.tolerance_scale == Approx(0.6 / 65535));
  for (int t = 0; t < 2; ++t)
    for (int c = 0; c < kChannels; ++c)
      for (std::size_t p = 0; p < 80; ++p) {
        CHECK(exr.F[t].plane[c][p] == f.tex.F[t].plane[c][p]);
        CHECK(exr.H[t].plane[c][p] == f.tex.H[t].plane[c][p]);
        const float step = png.F_scale[t][c] / 65535.0f;
        CHECK(std::fabs(png.F[t].plane[c][p] - f.tex.F[t].plane[c][p]) <= step);
      }
  CHECK(exr.albedo.plane[1] == f.tex.albedo.plane[1]);
  CHECK(exr.range.plane[2] == f.tex.range.plane[2]);
}

TEST_CASE("texture folders: malformed folders are refused naming the file", "[io][edit]") {
  SECTION("no folder / no sidecar") {
    CHECK_THROWS_AS(read_texture_folder("/no/such/dir", "exr", 10, 8, 2), InputError);
    Folder f;
    fs::remove(f.dir + "/textures.json");
    CHECK_THROWS_WITH(f.read(), Catch::Contains("textures.json"));
  }
  SECTION("sidecar JSON") {
    Folder f;
    write_text(f.dir + "/textures.json", "{\"format\": ");
    CHECK_THROWS_WITH(f.read(), Catch::Contains("invalid JSON"));
    auto j = Folder().sidecar();
    j["format"] = "something";
    f.sidecar(j);
    CHECK_THROWS_WITH(f.read(), Catch::Contains("format"));
    j = Folder().sidecar();
    j["version"] = 7;
    f.sidecar(j);
    CHECK_THROWS_WITH(f.read(), Catch::Contains("version"));
    j = Folder().sidecar();
    j["terms"] = 3;
    f.sidecar(j);
    CHECK_THROWS_WITH(f.read(), Catch::Contains("do not match the model"));
    j = Folder().sidecar();
    j["images"][1]["scale"][2] = -1;
    f.sidecar(j);
    CHECK_THROWS_WITH(f.read("png"), Catch::Contains("images[1].scale[2]"));
    j = Folder().sidecar();
    j["images"].erase(0);
    f.sidecar(j);
    CHECK_THROWS_WITH(f.read(), Catch::Contains("F.0 is missing"));
    j = Folder().sidecar();
    j["images"].push_back(j["images"][0]);
    f.sidecar(j);
    CHECK_THROWS_WITH(f.read(), Catch::Contains("listed twice"));
    j = Folder().sidecar();
    j["images"][0]["name"] = "F.9";
    f.sidecar(j);
    CHECK_THROWS_WITH(f.read(), Catch::Contains("unknown texture 'F.9'"));
  }
  SECTION("images") {
    Folder f;
    fs::remove(f.dir + "/H.1.exr");
    CHECK_THROWS_WITH(f.read(), Catch::Contains("H.1.exr"));
    write_text(f.dir + "/H.1.exr", "not an exr");
    CHECK_THROWS_WITH(f.read(), Catch::Contains("H.1.exr"));
    write_png(f.dir + "/F.0.png", Image(9, 8, 3, 0.5f), PngOptions{16, false, 1.0});
    CHECK_THROWS_WITH(f.read("png"), Catch::Contains("9x8"));
    write_png(f.dir + "/F.0.png", Image(10, 8, 1, 0.5f), PngOptions{16, false, 1.0});
    CHECK_THROWS_WITH(f.read("png"), Catch::Contains("R, G and B"));
    // A truncated PNG.
    Folder g;
    const std::string png = test::read_text(g.dir + "/albedo.png");
    write_text(g.dir + "/albedo.png", png.substr(0, png.size() / 2));
    CHECK_THROWS_WITH(g.read("png"), Catch::Contains("albedo.png"));
    CHECK_THROWS_AS(read_texture_folder(g.dir, "tiff", 10, 8, 2), InputError);
  }
  SECTION("negative EXR values are clamped with a counted warning") {
    Folder f;
    Image im(10, 8, 3, 0.5f);
    im.at(3, 2, 1) = -0.25f;
    write_exr_image(f.dir + "/F.1.exr", im);
    std::vector<std::string> w;
    const TextureSet t = read_texture_folder(f.dir, "exr", 10, 8, 2, &w);
    CHECK(t.F[1].plane[1][2 * 10 + 3] == 0.0f);
    REQUIRE(w.size() == 1);
  }
}

TEST_CASE("masks: PNG and EXR, size and range checked", "[io][edit]") {
  test::TempDir t;
  Image m(6, 4, 1, 0.25f);
  m.at(2, 1) = 1.0f;
  write_png(t.file("m.png"), m, PngOptions{16, false, 1.0});
  auto v = read_mask(t.file("m.png"), 6, 4);
  CHECK(v[1 * 6 + 2] == 1.0f);
  CHECK(v[0] == Approx(0.25).margin(1e-4));
  Image rgb(6, 4, 3, 0.5f);
  write_exr_image(t.file("m.exr"), rgb);
  CHECK(read_mask(t.file("m.exr"), 6, 4)[5] == 0.5f);
  CHECK_THROWS_WITH(read_mask(t.file("m.png"), 6, 5), Catch::Contains("6x4"));
  rgb.at(1, 1, 0) = 3.0f;
  write_exr_image(t.file("big.exr"), rgb);
  CHECK_THROWS_WITH(read_mask(t.file("big.exr"), 6, 4), Catch::Contains("outside [0, 1]"));
  write_text(t.file("junk.png"), "\x89PNG but not really");
  CHECK_THROWS_AS(read_mask(t.file("junk.png"), 6, 4), InputError);
  CHECK_THROWS_AS(read_mask(t.file("none.png"), 6, 4), InputError);
}

TEST_CASE("recipes: JSON steps and command-line steps parse to the same thing", "[io][edit]") {
  const auto steps = parse_recipe(R"({"edits": [
      {"op": "albedo", "scale": 1.5, "selection": {"seeds": [[1, 2], [3, 4]], "falloff": 0.5, "alpha": 0}},
      {"op": "filter", "kind": "unsharp", "sigma": 2, "amount": 0.5, "textures": "H"},
      {"op": "block", "points": [[0, 1.5], [9, 1.5]], "width": 2, "method": "refit", "sweeps": 3},
      {"op": "import-textures", "dir": "t", "format": "png"}]})",
                                  "r.json");
  REQUIRE(steps.size() == 4);
  CHECK(steps[0].albedo.value == std::array<double, 3>{1.5, 1.5, 1.5});
  CHECK(steps[0].selection.soft.seeds.size() == 2);
  CHECK(steps[0].selection.soft.falloff == 0.5);
  CHECK(steps[0].selection.soft.alpha == 0);
  CHECK(steps[1].filter.kind == FilterKind::Unsharp);
  CHECK_FALSE(steps[1].filter.on_f);
  CHECK(steps[2].stroke.method == BlockMethod::Refit);
  CHECK(steps[2].stroke.sweeps == 3);
  CHECK(steps[3].texture_format == "png");
  const EditStep cli = parse_step("albedo:scale=1.5:seeds=1,2/3,4:falloff=0.5:alpha=0", 1);
  CHECK(cli.albedo.value == steps[0].albedo.value);
  CHECK(cli.selection.soft.seeds.size() == 2);
  CHECK(cli.selection.soft.seeds[1].y == 4);
  CHECK(parse_step("block:points=0,1.5/9,1.5:width=2:method=refit:sweeps=3", 2).stroke.width == 2);
  CHECK_THROWS_WITH(parse_step("filter:sigma=1:amount=2", 3), Catch::Contains("only the unsharp filter"));
  CHECK_THROWS_WITH(parse_step("block:points=1,1/2,2:sweeps=3", 3), Catch::Contains("only the refit method"));
  CHECK_THROWS_WITH(parse_step("range:factor=2:factor=3", 3), Catch::Contains("given twice"));
  CHECK_THROWS_WITH(parse_step("albedo:set=0.5:mask=m.png:falloff=0.5", 3), Catch::Contains("go with seeds"));
  CHECK_THROWS_WITH(parse_recipe(R"({"edits": [{"op": "mix", "model": "b.exr", "t": 1.5}]})", "r.json"),
                    Catch::Contains("edits[0] (mix).t"));
  CHECK_THROWS_WITH(parse_recipe(R"({"edits": [{"op": 3}]})", "r.json"), Catch::Contains("edits[0]"));
  CHECK_THROWS_WITH(parse_recipe(R"([{"op": "reset"}])", "r.json"), Catch::Contains("JSON object"));
  CHECK_THROWS_WITH(parse_recipe(R"({"edits": [{"op": "reset", "selection": {"seeds": [[1, 1]]}}]})", "r.json"),
                    Catch::Contains("reset applies to every point"));
}
