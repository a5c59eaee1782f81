// `lucent render`: a picture from a mesh and a model with no other flags, the measured / SubEdit /
// ours comparison with EXR and glTF outputs, the JSON report, scene files, and bad input (mesh,
// scene, outputs) failing with the file and place named and nothing written.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "lucent/image.hpp"
#include "lucent/io.hpp"
#include "lucent/mesh_io.hpp"
#include "lucent/model_io.hpp"
#include "lucent/render.hpp"
#include "render_support.hpp"
#include "support.hpp"

using namespace lucent;
using lucent::test::run_cli;
using lucent::test::TempDir;

namespace {
struct Files {
  TempDir dir;
  std::string ours, sub, sample;
  Files() {
    const Model m = test::heterogeneous_model(12, 3, 0.25, 4);
    ours = dir.file("ours.exr"), sub = dir.file("sub.exr"), sample = dir.file("sample.exr");
    write_model(ours, m);
    write_model(sub, test::homogeneous_model(ModelKind::SubEdit, 12, 3, 0.25, 0.6, 1.5));
    write_atlas(sample, test::sample_of(m));
  }
  std::string q(const std::string& p) const { return "'" + p + "'"; }
};
const char* kSmall = " --width 64 --height 48 --detail 0.05 -q";
}  // namespace

TEST_CASE("cli render: a mesh and a model give a picture with no other flags", "[render][cli]") {
  Files f;
  const std::string out = f.dir.file("out.png");
  const auto r = run_cli("render procedural:torus --model " + f.q(f.ours) + " -o " + f.q(out) + kSmall + " --json");
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["vertices"].get<int>() > 100);
  CHECK(j["materials"][0]["octree_nodes"].get<int>() > 10);
  CHECK(j["materials"][0]["kind"] == "ours");
  CHECK(j["pass1_seconds"].get<double>() >= 0);
  const Image im = read_png(out);
  CHECK(im.width == 64);
  CHECK(im.height == 48);
  // The object is lit: its pixels are brighter than the background.
  float brightest = 0;
  for (float v : im.data) brightest = std::max(brightest, v);
  CHECK(brightest > 0.5f);
}

TEST_CASE("cli render: measured / SubEdit / ours side by side, with EXR and glTF", "[render][cli]") {
  Files f;
  const std::string png = f.dir.file("cmp.png"), exr = f.dir.file("cmp.exr"), glb = f.dir.file("lit.glb");
  const auto r = run_cli("render procedural:knot --sample " + f.q(f.sample) + " --subedit " + f.q(f.sub) + " --model " +
                         f.q(f.ours) + " -o " + f.q(png) + " --exr " + f.q(exr) + " --gltf " + f.q(glb) + kSmall +
                         " --lighting stripe --json");
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(j["materials"].size() == 3);
  CHECK(j["materials"][0]["label"] == "measured");
  CHECK(j["materials"][1]["label"] == "SubEdit");
  // The sample is the model's own reconstruction on the plane; on the knot the exit's material point
  // is not the entry's plus the offset, so the two differ where the material does: ours still
  // follows the data closer than SubEdit (radial).
  CHECK(j["materials"][2]["image_error_vs_measured"].get<double>() < 0.15);
  CHECK(j["materials"][1]["image_error_vs_measured"].get<double>() >
        j["materials"][2]["image_error_vs_measured"].get<double>());
  const Image sheet = read_png(png);
  CHECK(sheet.width > 3 * 64);
  CHECK(sheet.height > 2 * 48);
  const Image hdr = read_exr_image(exr);
  CHECK(hdr.width == 3 * 64);
  const Mesh lit = read_gltf(glb);
  CHECK(lit.vertex_count() == j["vertices"].get<std::size_t>());
  CHECK(test::read_text(glb).find("COLOR_0") != std::string::npos);
}

TEST_CASE("cli render: a scene file sets everything and names its errors", "[render][cli]") {
  Files f;
  const std::string scene = f.dir.file("scene.json"), out = f.dir.file("s.png");
  nlohmann::json s = {
      {"mesh", "procedural:sphere"},
      {"materials", {{"ours", "ours.exr"}}},
      {"mapping", {{"mode", "triplanar"}, {"size_mm", 8}}},
      {"lights",
       {{{"type", "spot"}, {"position", {0, 2, 3}}, {"cone_deg", 20}}, {{"type", "ambient"}, {"intensity", 0.1}}}},
      {"camera", {{"azimuth_deg", 10}, {"elevation_deg", 30}}},
      {"image", {{"width", 40}, {"height", 30}}},
      {"integrator", {{"epsilon", 0.2}, {"material_average", false}, {"window_edges", true}}}};
  std::ofstream(scene) << s.dump(2);
  auto r = run_cli("render --scene " + f.q(scene) + " -o " + f.q(out) + " -q --detail 0.05 --json");
  INFO(r.err);
  REQUIRE(r.code == 0);
  const auto j = nlohmann::json::parse(r.out);
  CHECK(j["mapping"] == "triplanar");
  CHECK(j["extent_mm"].get<double>() == Approx(8));
  CHECK(j["epsilon"].get<double>() == Approx(0.2));
  CHECK(j["material_average"] == false);  // the scene's node rules reach the integrator
  CHECK(j["window_edges"] == true);
  CHECK(j["node_quadrature"] == false);
  CHECK(j["power_cut"] == true);  // the default
  CHECK(read_png(out).width == 40);
  r = run_cli("render --scene " + f.q(scene) + " -o " + f.q(out) + " -q --detail 0.05 --json --quadrature --area-cut");
  REQUIRE(r.code == 0);
  CHECK(nlohmann::json::parse(r.out)["node_quadrature"] == true);  // a flag overrides the scene
  CHECK(nlohmann::json::parse(r.out)["power_cut"] == false);

  struct Bad {
    nlohmann::json patch;
    std::string where;
  };
  const std::vector<Bad> bad = {
      {{{"lights", {{{"type", "spot"}, {"cone_deg", 120}}}}}, "lights[0].cone_deg"},
      {{{"lights", {{{"type", "lazer"}}}}}, "lights[0].type"},
      {{{"camera", {{"fov", 30}}}}, "camera.fov"},  // a typo: the key is fov_deg
      {{{"image", {{"width", "wide"}}}}, "image.width"},
      {{{"mapping", {{"wrap", "tile"}}}}, "mapping.wrap"},
      {{{"integrator", {{"epsilon", -1}}}}, "integrator.epsilon"},
      {{{"integrator", {{"material_average", "no"}}}}, "integrator.material_average"},
  };
  for (const Bad& b : bad) {
    nlohmann::json t = s;
    t.merge_patch(b.patch);
    std::ofstream(scene) << t.dump(2);
    const std::string bad_out = f.dir.file("bad.png");
    r = run_cli("render --scene " + f.q(scene) + " -o " + f.q(bad_out) + " -q");
    INFO(b.where << ": " << r.err);
    CHECK(r.code != 0);
    CHECK(r.err.find("scene.json") != std::string::npos);
    CHECK(r.err.find(b.where) != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(bad_out));
  }
  std::ofstream(scene) << "{\"mesh\": ";
  r = run_cli("render --scene " + f.q(scene) + " -o " + f.q(out) + " -q");
  CHECK(r.code != 0);
  CHECK(r.err.find("not valid JSON") != std::string::npos);
}

TEST_CASE("cli render: bad meshes and outputs fail before any work and write nothing", "[render][cli]") {
  Files f;
  const std::string out = f.dir.file("o.png");
  std::ofstream(f.dir.file("junk.glb")) << "not a mesh at all";
  auto r = run_cli("render " + f.q(f.dir.file("junk.glb")) + " --model " + f.q(f.ours) + " -o " + f.q(out) + " -q");
  CHECK(r.code != 0);
  CHECK(r.err.find("junk.glb") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(out));
  // The output may not be an input.
  r = run_cli("render procedural:torus --model " + f.q(f.ours) + " -o " + f.q(f.ours) + " -q");
  CHECK(r.code != 0);
  CHECK(read_model(f.ours).width() == 12);  // untouched
  // No material at all, an unknown procedural mesh, a model passed as --subedit.
  CHECK(run_cli("render procedural:torus -o " + f.q(out) + " -q").code != 0);
  r = run_cli("render procedural:teapot --model " + f.q(f.ours) + " -o " + f.q(out) + " -q");
  CHECK(r.code != 0);
  CHECK(r.err.find("teapot") != std::string::npos);
  r = run_cli("render procedural:torus --subedit " + f.q(f.ours) + " -o " + f.q(out) + " -q");
  CHECK(r.code != 0);
  CHECK(r.err.find("not a SubEdit model") != std::string::npos);
  // A failing render leaves a pre-existing output as it was.
  std::ofstream(out) << "keep me";
  r = run_cli("render procedural:torus --model " + f.q(f.dir.file("missing.exr")) + " -o " + f.q(out) + " -q");
  CHECK(r.code != 0);
  CHECK(test::read_text(out) == "keep me");
  CHECK_FALSE(std::filesystem::exists(f.dir.file("missing.exr")));
}
