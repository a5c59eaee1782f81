// `lucent render mesh.glb --model m.exr -o out.png`: renders a mesh with a measured sample and/or
// models (paper §V), side by side with relative-error heat maps when more than one is given
// (Fig. 1: measured / SubEdit / ours). A JSON scene file covers mapping, lights, camera, image and
// integrator; flags override it. Every output is staged and appears only when all were written.
#include <fmt/core.h>

#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.hpp"
#include "io/output_guard.hpp"
#include "lucent/error.hpp"
#include "lucent/image.hpp"
#include "lucent/io.hpp"
#include "lucent/mesh_io.hpp"
#include "lucent/model_io.hpp"
#include "lucent/render.hpp"
#include "render_setup.hpp"

namespace lucent::cli {

namespace {

struct RenderArgs {
  std::string mesh, scene, sample, subedit, model, output, exr, gltf, lighting = "key", mapping, wrap;
  int width = 0, height = 0, ssaa = 0;
  double exposure = 0, epsilon = -1, size_mm = 0, mm_per_unit = 0, ior = 0, azimuth = 1e9, elevation = 1e9;
  double detail = 1;
  bool brute = false, json = false, quiet = false;
  bool no_average = false, quadrature = false, window_edges = false, area_cut = false;  // the hierarchy's node rules
};

// Command-line values replace the scene file's.
RenderScene scene_of(const RenderArgs& a) {
  RenderScene s = a.scene.empty() ? RenderScene{} : read_render_scene(a.scene);
  if (!a.mesh.empty()) s.mesh = a.mesh;
  if (!a.sample.empty()) s.sample = a.sample;
  if (!a.subedit.empty()) s.subedit = a.subedit;
  if (!a.model.empty()) s.model = a.model;
  if (a.width > 0) s.width = a.width;
  if (a.height > 0) s.height = a.height;
  if (a.ssaa > 0) s.ssaa = a.ssaa;
  if (a.exposure > 0) s.exposure = a.exposure;
  if (a.epsilon >= 0) s.integrator.epsilon = a.epsilon;
  if (a.brute) s.integrator.method = Integrator::BruteForce;
  if (a.no_average) s.integrator.material_average = false;
  if (a.quadrature) s.integrator.node_quadrature = true;
  if (a.window_edges) s.integrator.window_edges = true;
  if (a.area_cut) s.integrator.power_cut = false;
  if (a.size_mm > 0) s.mapping.fit_size_mm = a.size_mm;
  if (a.mm_per_unit > 0) s.mapping.mm_per_unit = a.mm_per_unit;
  if (!a.mapping.empty()) s.mapping.mode = mapping_mode_from_string(a.mapping);
  if (!a.wrap.empty()) s.mapping.wrap = wrap_mode_from_string(a.wrap);
  if (a.ior > 0) s.ior = a.ior;
  if (a.azimuth < 1e8) s.camera.azimuth_deg = a.azimuth;
  if (a.elevation < 1e8) s.camera.elevation_deg = a.elevation;
  if (s.mesh.empty()) throw InputError("", "mesh", "no mesh: give a .glb/.gltf file, procedural:<name> or a scene");
  if (s.sample.empty() && s.subedit.empty() && s.model.empty())
    throw InputError("", "--model", "no material: give --model, --subedit and/or --sample (or a scene's materials)");
  return s;
}

// Linear RGBA renderings side by side (the EXR output of a comparison).
Image side_by_side(const std::vector<Image>& r) {
  int w = 0;
  for (const Image& i : r) w += i.width;
  Image out(w, r[0].height, 4);
  int x0 = 0;
  for (const Image& i : r) {
    for (int y = 0; y < i.height; ++y)
      for (int x = 0; x < i.width; ++x)
        for (int c = 0; c < 4; ++c) out.at(x0 + x, y, c) = i.at(x, y, c);
    x0 += i.width;
  }
  return out;
}

void run_render(const RenderArgs& a) {
  const RenderScene sc = scene_of(a);
  OutputSet outs;
  if (!a.scene.empty()) outs.input(a.scene, "--scene");
  if (!is_procedural(sc.mesh)) outs.input(sc.mesh, "mesh");
  for (const auto& [path, opt] : {std::pair{sc.sample, "--sample"}, {sc.subedit, "--subedit"}, {sc.model, "--model"}})
    if (!path.empty()) outs.input(path, opt);
  outs.output(a.output, "-o");
  if (!a.exr.empty()) outs.output(a.exr, "--exr");
  if (!a.gltf.empty()) outs.output(a.gltf, "--gltf");
  outs.check();

  std::vector<std::string> warnings;
  const Mesh mesh = load_mesh(sc.mesh, a.detail, &warnings);
  const LoadedMaterials mats = load_materials(sc);
  const Context ctx = Context::from_env();
  Renderer r(ctx, mesh, sc.mapping, mats.geometry);
  for (const auto& w : r.report().warnings) warnings.push_back(w);
  for (const auto& w : warnings) std::fprintf(stderr, "lucent: warning: %s\n", w.c_str());
  CameraOptions co = sc.camera;
  co.aspect = double(sc.width) / sc.height;
  const CameraFrame cam = r.camera(co);
  const std::vector<Light> lights = sc.lights.empty() ? lighting_preset(a.lighting, mats.geometry) : sc.lights;
  const Pass1Result p1 = r.irradiance(lights, cam, sc.ior);
  if (!a.quiet) std::fprintf(stderr, "pass 1: %zu vertices, %.2f s\n", r.report().vertices, p1.seconds);

  std::vector<Image> renders;
  std::vector<Pass2Result> p2;
  for (const RenderMaterial& m : mats.list) {
    p2.push_back(r.integrate(m, p1.irradiance, sc.integrator, cam, sc.ior));
    renders.push_back(r.rasterize(p2.back().radiance, cam, sc.width, sc.height, sc.ssaa));
    if (!a.quiet) std::fprintf(stderr, "pass 2 (%s): %.2f s\n", m.label.c_str(), p2.back().seconds);
  }
  const double exposure = sc.exposure > 0 ? sc.exposure : auto_exposure(renders[0]);
  std::vector<std::string> labels;
  for (const auto& m : mats.list) labels.push_back(m.label);
  SheetOptions so;
  so.exposure = exposure;
  so.background = sc.background;
  so.reference = mats.has_measured ? 0 : -1;
  const Image picture =
      renders.size() == 1 ? display_image(renders[0], exposure, sc.background) : comparison_sheet(renders, labels, so);
  write_png(outs.stage(a.output), picture, PngOptions{8, false, 1.0});
  if (!a.exr.empty()) write_exr_image(outs.stage(a.exr), side_by_side(renders));
  if (!a.gltf.empty()) {
    std::vector<Vec3f> colors;
    for (const Rgbf& l : p2.back().radiance)
      colors.push_back({float(l[0] * exposure), float(l[1] * exposure), float(l[2] * exposure)});
    const bool glb = a.gltf.size() < 5 || a.gltf.compare(a.gltf.size() - 5, 5, ".gltf") != 0;
    write_gltf(outs.stage(a.gltf), r.surface_mesh(), colors, glb);
  }
  outs.commit();

  std::vector<double> errors;
  for (std::size_t k = 0; k < renders.size(); ++k)
    errors.push_back(mats.has_measured && k > 0 ? relative_error(renders[k], renders[0]) : 0.0);
  print_render_report(a.json, sc, r, mats, p1, p2, errors, exposure, warnings, {a.output, a.exr, a.gltf});
}

}  // namespace

void add_render_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("render", "Render a mesh with a measured sample, SubEdit and/or our model (paper §V)");
  auto a = std::make_shared<RenderArgs>();
  cmd->add_option("mesh", a->mesh, "Mesh (.glb, .gltf) or procedural:knot|torus|sphere|patch");
  cmd->add_option("--model", a->model, "Model file (ours, or a SubEdit model)");
  cmd->add_option("--subedit", a->subedit, "SubEdit model file");
  cmd->add_option("--sample", a->sample, "Measured sample atlas (the reference of the error maps)");
  cmd->add_option("--scene", a->scene, "JSON scene file (docs/rendering.md); flags override it");
  cmd->add_option("-o,--output", a->output, "PNG to write (sRGB; a comparison sheet for several materials)")
      ->required();
  cmd->add_option("--exr", a->exr, "Also write the linear HDR rendering(s) as RGBA EXR");
  cmd->add_option("--gltf", a->gltf, "Also write the lit mesh with COLOR_0 (.glb, or .gltf)");
  cmd->add_option("--lighting", a->lighting,
                  "Lights when the scene gives none: key, stripe (Fig. 1c-d), back (Fig. 6c)")
      ->check(CLI::IsMember({"key", "stripe", "back"}))
      ->capture_default_str();
  cmd->add_option("--width", a->width, "Image width (default 800)")->check(CLI::Range(8, 16384));
  cmd->add_option("--height", a->height, "Image height (default 600)")->check(CLI::Range(8, 16384));
  cmd->add_option("--ssaa", a->ssaa, "Samples per pixel per axis (default 2)")->check(CLI::Range(1, 8));
  cmd->add_option("--exposure", a->exposure, "Linear exposure (default: automatic)")->check(CLI::PositiveNumber);
  cmd->add_option("--epsilon", a->epsilon,
                  "Octree criterion: power (or, with --area-cut, area) / dist^2 (default 0.05)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--brute-force", a->brute, "Every vertex pair inside the support (the reference)");
  cmd->add_flag("--no-average", a->no_average,
                "Nodes used whole keep their representative's material point (no node material averages)");
  cmd->add_flag("--quadrature", a->quadrature, "Whole nodes by the 3-point rule over their spread");
  cmd->add_flag("--window-edges", a->window_edges, "Descend nodes that cover the window's edge");
  cmd->add_flag("--area-cut", a->area_cut, "Open nodes by area / dist^2 alone (Jensen & Buhler), not by their light");
  cmd->add_option("--size-mm", a->size_mm, "Largest extent of the object in mm (default: 10 window radii)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--mm-per-unit", a->mm_per_unit, "Scene scale instead of --size-mm")->check(CLI::PositiveNumber);
  cmd->add_option("--mapping", a->mapping, "auto, uv, planar, triplanar")
      ->check(CLI::IsMember({"auto", "uv", "planar", "triplanar"}));
  cmd->add_option("--wrap", a->wrap, "repeat, mirror, clamp")->check(CLI::IsMember({"repeat", "mirror", "clamp"}));
  cmd->add_option("--ior", a->ior, "Refractive index (default 1.5)")->check(CLI::Range(1.0, 3.0));
  cmd->add_option("--azimuth", a->azimuth, "Auto camera azimuth in degrees (default 30)");
  cmd->add_option("--elevation", a->elevation, "Auto camera elevation in degrees (default 20)")
      ->check(CLI::Range(-89.9, 89.9));
  cmd->add_option("--detail", a->detail, "Tessellation of a procedural mesh (default 1)")
      ->check(CLI::Range(0.01, 64.0));
  cmd->add_flag("--json", a->json, "Machine-readable report on stdout");
  cmd->add_flag("-q,--quiet", a->quiet, "No progress on stderr");
  cmd->callback([a] { run_render(*a); });
}

}  // namespace lucent::cli
