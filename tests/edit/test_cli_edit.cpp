// `lucent edit` and `lucent view` end to end: steps and recipes, the recorded recipe, JSON
// reports, textures out and back, masks, and every kind of bad recipe failing with the entry named
// and nothing written.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "edit/edit_support.hpp"
#include "lucent/edit.hpp"
#include "lucent/image.hpp"
#include "lucent/model_io.hpp"
#include "support.hpp"

using namespace lucent;
namespace fs = std::filesystem;

namespace {

void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

struct Files {
  test::TempDir t;
  std::string model = t.file("m.exr"), donor = t.file("d.exr"), sub = t.file("s.exr"), out = t.file("out.exr");
  Files() {
    write_model(model, test::synthetic_model(16, 12, 3, 2, 1));
    write_model(donor, test::synthetic_model(10, 8, 3, 3, 2, 0.2));
    write_model(sub, test::synthetic_model(16, 12, 3, 0, 3, 0.25, ModelKind::SubEdit));
  }
  test::CliResult edit(const std::string& args) {
    return test::run_cli("edit '" + model + "' -o '" + out + "' " + args);
  }
};

}  // namespace

TEST_CASE("cli edit: steps in order, the recipe recorded, a JSON report", "[edit][cli]") {
  Files f;
  const auto r = f.edit("albedo:scale=1.2,1,0.8:seeds=4,5:falloff=0.6 range:factor=1.5 transfer:donor=" + f.donor +
                        " filter:kind=unsharp:sigma=1:amount=0.5 block:points=2,5.5/13,5.5:strength=0.9 --json -q");
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(j["steps"].size() == 5);
  CHECK(j["steps"][0]["op"] == "albedo");
  CHECK(j["steps"][0]["selected"].get<int>() > 0);
  CHECK(j["steps"][0]["selected"].get<int>() < 16 * 12);
  CHECK(j["terms_before"] == 2);
  CHECK(j["terms_after"] == 9);  // donor's 3, tripled by the stroke
  CHECK(j["before"]["albedo"]["R"]["mean"].get<double>() > 0);
  CHECK(j["after"]["range_mm"]["G"]["max"].get<double>() > 0);
  const Model m = read_model(f.out);
  const auto rec = nlohmann::json::parse(m.edit_recipe);
  REQUIRE(rec.size() == 5);
  CHECK(rec[1]["op"] == "range");
  CHECK(rec[2]["donor"] == f.donor);
  // A second edit appends to the record.
  const std::string out2 = f.t.file("out2.exr");
  REQUIRE(test::run_cli("edit '" + f.out + "' -o '" + out2 + "' --reset -q").code == 0);
  CHECK(nlohmann::json::parse(read_model(out2).edit_recipe).size() == 6);
  CHECK(read_model(out2).edits.identity());
}

TEST_CASE("cli edit: recipes from JSON, masks, selection out", "[edit][cli]") {
  Files f;
  Image mask(16, 12, 1, 0.0f);
  for (int y = 0; y < 12; ++y)
    for (int x = 8; x < 16; ++x) mask.at(x, y) = 1.0f;
  const std::string mpath = f.t.file("mask.png");
  write_png(mpath, mask, PngOptions{8, false, 1.0});
  write_text(f.t.file("r.json"), R"({"format": "lucent-edit-recipe", "version": 1, "edits": [
      {"op": "albedo", "set": [0.3, 0.3, 0.3], "selection": {"mask": ")" +
                                     mpath + R"("}},
      {"op": "range", "factor": [1.2, 1.2, 1.2]}]})");
  const std::string sel = f.t.file("sel.png");
  const auto r = f.edit("--recipe '" + f.t.file("r.json") + "' --selection-out '" + sel + "' -q");
  INFO(r.err);
  REQUIRE(r.code == 0);
  Editor e(read_model(f.out));
  const Model m0 = read_model(f.model);
  CHECK(e.maps().albedo[0][5 * 16 + 12] == Approx(0.3).epsilon(1e-4));
  CHECK(e.maps().albedo[0][5 * 16 + 2] == Approx(Editor(m0).maps().albedo[0][5 * 16 + 2]).epsilon(1e-4));
  const Image s = read_png(sel);
  CHECK(s.width == 16);
  CHECK(s.at(12, 5) == 1.0f);
  CHECK(s.at(2, 5) == 0.0f);
}

TEST_CASE("cli edit: textures exported and imported back", "[edit][cli]") {
  Files f;
  const std::string dir = f.t.file("tex");
  REQUIRE(test::run_cli("edit '" + f.model + "' -o '" + f.out + "' export-textures:dir=" + dir + " -q").code == 0);
  CHECK(fs::exists(dir + "/textures.json"));
  CHECK(fs::exists(dir + "/F.1.png"));
  CHECK(fs::exists(dir + "/H.0.exr"));
  CHECK(fs::exists(dir + "/albedo.png"));
  for (const char* format : {"exr", "png"}) {
    const std::string back = f.t.file(std::string("back-") + format + ".exr");
    const auto r = test::run_cli("edit '" + f.model + "' -o '" + back + "' import-textures:dir=" + dir +
                                 ":format=" + format + " -q");
    INFO(format << ": " << r.err);
    REQUIRE(r.code == 0);
    CHECK(test::same_model(read_model(back), read_model(f.model)));  // unchanged textures: bit for bit
  }
}

TEST_CASE("cli edit: bad recipes name the entry, exit non-zero and write nothing", "[edit][cli]") {
  Files f;
  const std::string rp = f.t.file("bad.json");
  auto bad = [&](const std::string& edits, const std::string& expect) {
    write_text(rp, R"({"edits": [{"op": "reset"}, )" + edits + "]}");
    const auto r = f.edit("--recipe '" + rp + "' -q");
    INFO(edits << "\n" << r.err);
    CHECK(r.code != 0);
    CHECK_THAT(r.err, Catch::Contains(expect));
    CHECK_FALSE(fs::exists(f.out));
  };
  bad(R"({"op": "sharpen"})", "edits[1].op");
  bad(R"({"op": "filter"})", "edits[1] (filter).sigma: missing required field");
  bad(R"({"op": "filter", "sigma": "wide"})", "must be a number");
  bad(R"({"op": "filter", "sigma": 2, "sigmaa": 3})", "unknown field 'sigmaa'");
  bad(R"({"op": "block", "points": [[1, 1], [5, 5]], "strength": 2})", "strength: value 2 is outside");
  bad(R"({"op": "albedo", "set": [0.5, 0.5]})", "array of 3 numbers");
  bad(R"({"op": "albedo", "scale": 2, "selection": {"seeds": [[16, 3]]}})", "lies outside the 16x12 sample");
  bad(R"({"op": "albedo", "scale": 2, "selection": {"seeds": [[1.5, 3]]}})", "integer pixel");
  bad(R"({"op": "transfer", "donor": ")" + f.sub + R"("})", "SubEdit");
  bad(R"({"op": "transfer", "donor": "/no/such/model.exr"})", "no such file");
  bad(R"({"op": "mix", "model": ")" + f.donor + R"(", "t": 0.5})", "differs from the edited model");
  write_text(rp, R"({"edits": [{"op": "reset"},)");
  auto r = f.edit("--recipe '" + rp + "' -q");
  CHECK(r.code != 0);
  CHECK_THAT(r.err, Catch::Contains("invalid JSON"));
  write_text(rp, R"({"edit": []})");
  CHECK_THAT(f.edit("--recipe '" + rp + "' -q").err, Catch::Contains("unknown top-level field"));
  // Command-line steps fail the same way, naming the step.
  r = f.edit("range:factor=-1 -q");
  CHECK(r.code != 0);
  CHECK_THAT(r.err, Catch::Contains("op 1 (range).factor"));
  r = f.edit("albedo:scale -q");
  CHECK_THAT(r.err, Catch::Contains("not key=value"));
  CHECK_FALSE(fs::exists(f.out));
  // SubEdit models take albedo and range, refuse F/H steps before any work.
  r = test::run_cli("edit '" + f.sub + "' -o '" + f.out + "' range:factor=2 filter:sigma=1 -q");
  CHECK(r.code != 0);
  CHECK_THAT(r.err, Catch::Contains("op 2 (filter)"));
  CHECK_FALSE(fs::exists(f.out));
  CHECK(test::run_cli("edit '" + f.sub + "' -o '" + f.out + "' range:factor=2 albedo:scale=0.9 -q").code == 0);
}

TEST_CASE("cli edit: an output that is also an input is refused", "[edit][cli]") {
  Files f;
  const auto before = test::read_text(f.model);
  const auto r = test::run_cli("edit '" + f.model + "' -o '" + f.model + "' range:factor=2 -q");
  CHECK(r.code != 0);
  CHECK_THAT(r.err, Catch::Contains("same file as the input"));
  CHECK(test::read_text(f.model) == before);
  const auto r2 = test::run_cli("edit '" + f.model + "' -o '" + f.donor + "' transfer:donor=" + f.donor + " -q");
  CHECK(r2.code != 0);
}

TEST_CASE("cli view: every picture kind is written", "[edit][cli]") {
  Files f;
  const std::string edited = f.t.file("e.exr");
  REQUIRE(test::run_cli("edit '" + f.model + "' -o '" + edited + "' range:factor=2 -q").code == 0);
  for (const std::string& mode :
       std::vector<std::string>{"--sheet", "--maps", "--lit", "--profiles 3,4/10,8 --compare '" + f.sub + "'",
                                "--before '" + f.model + "'"}) {
    const std::string png = f.t.file("v.png");
    fs::remove(png);
    const auto r = test::run_cli("view '" + edited + "' " + mode + " -o '" + png + "'");
    INFO(mode << "\n" << r.err);
    REQUIRE(r.code == 0);
    const Image im = read_png(png);
    CHECK(im.width > 50);
    CHECK(im.height > 50);
  }
  CHECK(test::run_cli("view '" + edited + "' --profiles 30,4 -o '" + f.t.file("x.png") + "'").code != 0);
  CHECK(test::run_cli("view '" + f.sub + "' --sheet -o '" + f.t.file("x.png") + "'").code != 0);
}
