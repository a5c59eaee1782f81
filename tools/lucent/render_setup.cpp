// Mesh and material loading, lighting presets and the report of `lucent render`.
#include "render_setup.hpp"

#include <fmt/core.h>

#include <cstdio>
#include <nlohmann/json.hpp>

#include "lucent/error.hpp"
#include "lucent/io.hpp"
#include "lucent/mesh_io.hpp"
#include "lucent/model_io.hpp"

namespace lucent::cli {

bool is_procedural(const std::string& mesh) {
  return mesh.rfind("procedural:", 0) == 0;
}

Mesh load_mesh(const std::string& mesh, double detail, std::vector<std::string>* warnings) {
  if (is_procedural(mesh)) return procedural_mesh(mesh.substr(11), detail);
  GltfReadReport rep;
  Mesh m = read_gltf(mesh, &rep);
  if (warnings)
    for (const auto& w : rep.warnings) warnings->push_back(mesh + ": " + w);
  return m;
}

LoadedMaterials load_materials(const RenderScene& s) {
  LoadedMaterials L;
  auto add = [&](const std::string& file, const std::string& label, const Sample* sp, const Model* mp) {
    RenderMaterial m;
    m.sample = sp, m.model = mp, m.label = label;
    const MaterialGeometry g = m.geometry();
    if (L.list.empty()) {
      L.geometry = g;
    } else if (g.width != L.geometry.width || g.height != L.geometry.height || g.radius != L.geometry.radius ||
               g.pitch_mm != L.geometry.pitch_mm) {
      throw InputError(file, "",
                       "its sample geometry (" + std::to_string(g.width) + "x" + std::to_string(g.height) + ", R " +
                           std::to_string(g.radius) + ") differs from " + L.files[0] + "'s");
    }
    L.list.push_back(m);
    L.files.push_back(file);
  };
  if (!s.sample.empty()) {
    std::vector<std::string> w;
    L.sample = std::make_unique<Sample>(read_atlas(s.sample, &w));
    for (const auto& x : w) std::fprintf(stderr, "lucent: warning: %s\n", x.c_str());
    add(s.sample, "measured", L.sample.get(), nullptr);
    L.has_measured = true;
  }
  if (!s.subedit.empty()) {
    L.subedit = std::make_unique<Model>(read_model(s.subedit));
    if (L.subedit->kind() != ModelKind::SubEdit)
      throw InputError(s.subedit, "--subedit", "is a model of kind 'ours', not a SubEdit model (use --model)");
    add(s.subedit, "SubEdit", nullptr, L.subedit.get());
  }
  if (!s.model.empty()) {
    L.model = std::make_unique<Model>(read_model(s.model));
    add(s.model,
        L.model->kind() == ModelKind::SubEdit ? "SubEdit" : (L.model->edits.identity() ? "ours" : "ours (edited)"),
        nullptr, L.model.get());
  }
  return L;
}

std::vector<Light> lighting_preset(const std::string& name, const MaterialGeometry& g) {
  if (name == "key") return default_lights();
  const Light sky = ambient_sky(0.04);
  if (name == "stripe") {  // a projector above the camera, stripes a few scattering radii wide
    Light p;
    p.type = LightType::Stripe;
    p.camera_relative = true;
    p.position = {-0.8, 1.2, 3.0};
    p.cone_deg = 40;
    p.falloff_deg = 5;
    p.period_mm = 2.0 * std::max(1, g.radius) * g.pitch_mm;
    p.duty = 0.5;
    p.orientation_deg = 20;
    return {p, sky};
  }
  if (name == "back") {  // from behind the object: light seen through its thin parts
    Light b;
    b.type = LightType::Back;
    b.elevation_deg = 25;
    return {b, sky};
  }
  throw InputError("", "--lighting", "unknown preset '" + name + "' (key, stripe, back)");
}

void print_render_report(bool json, const RenderScene& sc, const Renderer& r, const LoadedMaterials& mats,
                         const Pass1Result& p1, const std::vector<Pass2Result>& p2, const std::vector<double>& errors,
                         double exposure, const std::vector<std::string>& warnings, const OutputNames& out) {
  const SurfaceReport& s = r.report();
  if (json) {
    nlohmann::json j = {{"mesh", sc.mesh},
                        {"input_vertices", s.input_vertices},
                        {"input_triangles", s.input_triangles},
                        {"vertices", s.vertices},
                        {"triangles", s.triangles},
                        {"refine_passes", s.refine_passes},
                        {"vertex_cap_hit", s.vertex_cap_hit},
                        {"mm_per_unit", s.mm_per_unit},
                        {"extent_mm", s.extent_mm},
                        {"max_edge_mm", s.max_edge_mm},
                        {"mean_edge_mm", s.mean_edge_mm},
                        {"area_mm2", s.area_mm2},
                        {"mapping", to_string(s.mapping)},
                        {"mm_per_uv", s.mm_per_uv},
                        {"epsilon", sc.integrator.method == Integrator::BruteForce ? 0.0 : sc.integrator.epsilon},
                        {"integrator", sc.integrator.method == Integrator::BruteForce ? "brute-force" : "hierarchical"},
                        {"leaf_size", sc.integrator.leaf_size},
                        {"material_average", sc.integrator.material_average},
                        {"node_quadrature", sc.integrator.node_quadrature},
                        {"window_edges", sc.integrator.window_edges},
                        {"power_cut", sc.integrator.power_cut},
                        {"pass1_seconds", p1.seconds},
                        {"shadow_rays", p1.shadow_rays},
                        {"exposure", exposure},
                        {"image", {{"width", sc.width}, {"height", sc.height}, {"ssaa", sc.ssaa}}},
                        {"outputs", {{"png", out.png}, {"exr", out.exr}, {"gltf", out.gltf}}},
                        {"warnings", warnings}};
    for (std::size_t k = 0; k < p2.size(); ++k)
      j["materials"].push_back({{"label", mats.list[k].label},
                                {"kind", mats.list[k].kind()},
                                {"file", mats.files[k]},
                                {"pass2_seconds", p2[k].seconds},
                                {"octree_seconds", p2[k].octree_seconds},
                                {"octree_nodes", p2[k].octree_nodes},
                                {"octree_bytes", p2[k].octree_bytes},
                                {"evaluations", p2[k].evaluations},
                                {"device_bytes", p2[k].device_bytes},
                                {"image_error_vs_measured", mats.has_measured && k > 0 ? errors[k] : 0.0}});
    std::puts(j.dump(2).c_str());
    return;
  }
  fmt::print("mesh {}: {} vertices, {} triangles -> {} vertices, {} triangles after refinement ({} passes{})\n",
             sc.mesh, s.input_vertices, s.input_triangles, s.vertices, s.triangles, s.refine_passes,
             s.vertex_cap_hit ? ", vertex cap hit" : "");
  fmt::print("scale {:.4g} mm per unit (extent {:.1f} mm), edges <= {:.3f} mm (mean {:.3f}), mapping {}", s.mm_per_unit,
             s.extent_mm, s.max_edge_mm, s.mean_edge_mm, to_string(s.mapping));
  if (s.mapping == MappingMode::UV) fmt::print(" at {:.3g} mm per UV unit", s.mm_per_uv);
  fmt::print("\npass 1: {:.3f} s ({} shadow rays)\n", p1.seconds, p1.shadow_rays);
  fmt::print("{:<16} {:>10} {:>10} {:>12} {:>14} {:>12}\n", "material", "pass 2 s", "octree s", "nodes", "evaluations",
             "vs measured");
  for (std::size_t k = 0; k < p2.size(); ++k)
    fmt::print("{:<16} {:>10.3f} {:>10.3f} {:>12} {:>14} {:>12}\n", mats.list[k].label, p2[k].seconds,
               p2[k].octree_seconds, p2[k].octree_nodes, p2[k].evaluations,
               mats.has_measured && k > 0 ? fmt::format("{:.4f}", errors[k]) : std::string("-"));
  fmt::print("wrote {}", out.png);
  if (!out.exr.empty()) fmt::print(", {}", out.exr);
  if (!out.gltf.empty()) fmt::print(", {}", out.gltf);
  fmt::print(" (exposure {:.4g})\n", exposure);
}

}  // namespace lucent::cli
