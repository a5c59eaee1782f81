// `lucent bench render`: the renderer's speed on the selected device beside its measured peak:
// surface and octree build, pass 1, pass 2 brute force against the hierarchy over epsilon (time
// and RMS error: the error-vs-time curve), the relighting frame rate (cached cut: each frame a
// node-irradiance update and a sparse weighted sum), memory, and the hierarchy's speedup against
// the number of vertices inside the profile's support (smaller objects hold more of them).
#include <fmt/core.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "io/output_guard.hpp"
#include "lucent/bench.hpp"
#include "lucent/image.hpp"
#include "lucent/model_io.hpp"
#include "render_setup.hpp"

namespace lucent::cli {

namespace {

struct BenchRenderArgs {
  std::string mesh = "procedural:knot", model, plot;
  double size_mm = 0, detail = 1;
  std::vector<double> epsilons{0.005, 0.01, 0.02, 0.05, 0.1, 0.2};
  std::vector<double> sweep{1.0, 0.7, 0.5, 0.35};  ///< object sizes relative to the default
  int frames = 20, brute_stride = 0;
  bool json = false, no_peak = false, quadrature = false;
  int leaf = 8;
  double relight_epsilon = 0;
};

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// A heterogeneous, anisotropic model (32 x 32, R = 8, pitch 0.25 mm, T = 8) for runs without a
// model file: smooth radial profiles of varying range, positive F and H patterns.
Model synthetic_model() {
  const int W = 32, R = 8, T = 8;
  const double pitch = 0.25, pi = 3.141592653589793;
  Model m(ModelKind::Ours, W, W, R, pitch, RadialKnots::for_window(8, R), T);
  for (int c = 0; c < kChannels; ++c)
    for (int i = 0; i < m.points(); ++i) {
      const double x = i % W, y = i / W, l = 1.5 * (1 + 0.3 * c) * (0.8 + 0.4 * std::sin(0.4 * x) * std::cos(0.3 * y));
      for (int s = 0; s < m.knot_count(); ++s)
        m.iso(c, i)[s] = float(0.7 / (2 * pi * l * l * pitch * pitch) * std::exp(-m.knots().radius(s) / l));
      for (int t = 0; t < T; ++t) {
        m.factors(c).f(i, t) = float(0.5 + 0.4 * std::cos(0.9 * t + 0.2 * x - 0.3 * y + c));
        m.factors(c).h(t, i) = float(0.6 + 0.35 * std::sin(0.6 * t + 0.4 * y + 0.25 * x));
      }
    }
  return m;
}

std::size_t peak_rss_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return std::size_t(u.ru_maxrss) * 1024;
}

// Relative RMS over the vertices a strided brute force evaluated (every stride-th in octree
// order is not known here, so compare where the reference is non-zero or was computed).
double rms_on(const std::vector<Rgbf>& a, const std::vector<Rgbf>& ref, const std::vector<char>& mask) {
  double num = 0, den = 0;
  for (std::size_t v = 0; v < a.size(); ++v) {
    if (!mask[v]) continue;
    for (int c = 0; c < 3; ++c) num += double(a[v][c] - ref[v][c]) * (a[v][c] - ref[v][c]), den += double(ref[v][c]) * ref[v][c];
  }
  return den > 0 ? std::sqrt(num / den) : 0.0;
}

struct Run {
  double seconds = 0, rms = 0;
  std::size_t evaluations = 0;
};

struct SweepRow {
  double size_mm = 0, support_vertices = 0, brute_s = 0, hier_s = 0, speedup = 0, rms = 0;
  std::size_t vertices = 0;
  double evaluations_per_vertex = 0;
};

// Brute force (on every stride-th query) and the hierarchy at epsilon on one renderer.
std::pair<Run, Run> compare(Renderer& r, const RenderMaterial& m, const std::vector<Rgbf>& E, const CameraFrame& cam,
                            double eps, bool quadrature, int leaf, int stride, std::vector<Rgbf>* brute_out,
                            std::vector<char>* mask_out) {
  IntegratorOptions b;
  b.method = Integrator::BruteForce;
  b.query_stride = stride;
  const Pass2Result pb = r.integrate(m, E, b, cam, kDefaultIor);
  std::vector<char> mask(E.size());
  for (std::size_t v = 0; v < E.size(); ++v) mask[v] = pb.exitance[v][0] + pb.exitance[v][1] + pb.exitance[v][2] > 0;
  IntegratorOptions h;
  h.epsilon = eps;
  h.node_quadrature = quadrature;
  h.leaf_size = leaf;
  const Pass2Result ph = r.integrate(m, E, h, cam, kDefaultIor);
  Run rb{pb.seconds * stride, 0, pb.evaluations * std::size_t(stride)};
  Run rh{ph.seconds, rms_on(ph.exitance, pb.exitance, mask), ph.evaluations};
  if (brute_out) *brute_out = pb.exitance;
  if (mask_out) *mask_out = mask;
  return {rb, rh};
}

void run_bench_render(const BenchRenderArgs& a) {
  OutputSet outs;
  if (!a.plot.empty()) outs.output(a.plot, "--plot");
  if (!a.model.empty()) outs.input(a.model, "--model");
  outs.check();
  const Context ctx = Context::from_env();
  const PeakResult peak = a.no_peak ? PeakResult{} : measure_peak(ctx, 3, true);
  std::vector<std::string> warnings;
  const Mesh mesh = load_mesh(a.mesh, a.detail, &warnings);
  const Model model = a.model.empty() ? synthetic_model() : read_model(a.model);
  const RenderMaterial mat{nullptr, &model, "ours"};
  const MaterialGeometry g = MaterialGeometry::of(model);
  MappingOptions mo;
  mo.fit_size_mm = a.size_mm;
  double t0 = now();
  Renderer r(ctx, mesh, mo, g);
  const double surface_s = now() - t0;
  const SurfaceReport rep = r.report();
  const CameraFrame cam = r.camera({});
  const std::vector<Light> lights = default_lights();
  r.irradiance(lights, cam, kDefaultIor);  // warm-up: kernel build
  const Pass1Result p1 = r.irradiance(lights, cam, kDefaultIor);
  IntegratorOptions warm;
  warm.leaf_size = a.leaf;
  warm.epsilon = 1e6;  // builds the octree and the kernel, evaluates little
  const Pass2Result pw = r.integrate(mat, p1.irradiance, warm, cam, kDefaultIor);
  const int N = int(rep.vertices);
  const int stride = a.brute_stride > 0 ? a.brute_stride : std::max(1, N / 20000);

  // The error-vs-time curve over epsilon, against one brute-force run.
  std::vector<Rgbf> brute;
  std::vector<char> mask;
  const bool quad = a.quadrature;
  const auto base = compare(r, mat, p1.irradiance, cam, a.epsilons[0], quad, a.leaf, stride, &brute, &mask);
  std::vector<Run> curve;
  for (double eps : a.epsilons) {
    IntegratorOptions h;
    h.epsilon = eps;
    h.node_quadrature = quad;
    h.leaf_size = a.leaf;
    const Pass2Result ph = r.integrate(mat, p1.irradiance, h, cam, kDefaultIor);
    curve.push_back({ph.seconds, rms_on(ph.exitance, brute, mask), ph.evaluations});
  }
  const double default_eps = IntegratorOptions{}.epsilon;

  // Relighting: the cut of the default epsilon cached; the light turns around the object.
  IntegratorOptions ro = relight_options();
  if (a.relight_epsilon > 0) ro.epsilon = a.relight_epsilon;
  ro.leaf_size = a.leaf;
  auto cache = r.relight_cache(mat, ro);
  std::vector<double> frame_s, pass1_s;
  double relight_rms = 0;
  for (int f = 0; f < a.frames; ++f) {
    std::vector<Light> L = lights;
    const double ang = 6.283185307179586 * f / std::max(1, a.frames);
    L[0].direction = {std::cos(ang) * 0.8, 0.6, std::sin(ang) * 0.8};
    const Pass1Result p = r.irradiance(L, cam, kDefaultIor);
    double s = 0;
    const auto M = cache->exitance(p.irradiance, &s);
    pass1_s.push_back(p.seconds);
    frame_s.push_back(s);
    if (f == a.frames / 2) {  // one frame against brute force under its own light
      IntegratorOptions b;
      b.method = Integrator::BruteForce;
      b.query_stride = stride;
      const Pass2Result pb = r.integrate(mat, p.irradiance, b, cam, kDefaultIor);
      std::vector<char> mk(pb.exitance.size());
      for (std::size_t v = 0; v < mk.size(); ++v) mk[v] = pb.exitance[v][0] + pb.exitance[v][1] + pb.exitance[v][2] > 0;
      relight_rms = rms_on(M, pb.exitance, mk);
    }
  }
  std::vector<double> sorted = frame_s;
  std::sort(sorted.begin(), sorted.end());
  const double median_frame = sorted.empty() ? 0 : sorted[sorted.size() / 2];

  // Speedup against the vertices inside the support: the object shrinks, the support stays.
  std::vector<SweepRow> sweep;
  const double fit0 = rep.extent_mm;
  for (double f : a.sweep) {
    MappingOptions m2 = mo;
    m2.fit_size_mm = fit0 * f;
    Renderer r2(ctx, mesh, m2, g);
    const CameraFrame c2 = r2.camera({});
    const auto E2 = r2.irradiance(lights, c2, kDefaultIor).irradiance;
    r2.integrate(mat, E2, warm, c2, kDefaultIor);
    const auto [rb, rh] = compare(r2, mat, E2, c2, default_eps, quad, a.leaf, stride, nullptr, nullptr);
    sweep.push_back({m2.fit_size_mm, double(rb.evaluations) / double(r2.report().vertices), rb.seconds, rh.seconds,
                     rb.seconds / rh.seconds, rh.rms, r2.report().vertices,
                     double(rh.evaluations) / double(r2.report().vertices)});
  }

  if (!a.plot.empty()) {
    PlotSeries s;
    s.name = "hierarchy, epsilon " + fmt::format("{:g} .. {:g}", a.epsilons.front(), a.epsilons.back());
    for (const Run& c : curve) s.x.push_back(c.seconds), s.y.push_back(std::max(c.rms, 1e-6));
    PlotSeries b;
    b.name = "brute force (RMS 0)";
    b.x = {base.first.seconds};
    b.y = {1e-6};
    b.color = {0.85f, 0.33f, 0.1f};
    PlotOptions po;
    po.title = fmt::format("pass 2 on {} ({} vertices, {:.0f} in support)", a.mesh, N,
                           double(base.first.evaluations) / N);
    po.x_label = "seconds";
    po.y_label = "relative RMS vs brute force";
    po.log_x = po.log_y = true;
    write_png(outs.stage(a.plot), plot({s, b}, po), PngOptions{8, false, 1.0});
    outs.commit();
  }

  nlohmann::json j = {
      {"benchmark", "render"},
      {"device", ctx.device().device_name},
      {"peak_fma_gflops", peak.fma_gflops},
      {"peak_copy_gbps", peak.copy_gbps},
      {"mesh", a.mesh},
      {"model", a.model.empty() ? "synthetic 32x32 R 8 T 8" : a.model},
      {"input_vertices", rep.input_vertices},
      {"vertices", rep.vertices},
      {"extent_mm", rep.extent_mm},
      {"support_mm", std::sqrt(2.0) * g.radius * g.pitch_mm},
      {"support_vertices", double(base.first.evaluations) / N},
      {"surface_seconds", surface_s},
      {"octree_seconds", pw.octree_seconds},
      {"octree_nodes", pw.octree_nodes},
      {"octree_bytes", pw.octree_bytes},
      {"pass1_seconds", p1.seconds},
      {"brute_force_seconds", base.first.seconds},
      {"brute_force_evaluations", base.first.evaluations},
      {"brute_force_stride", stride},
      {"relight_cache_seconds", cache->build_seconds()},
      {"relight_entries", cache->entries()},
      {"relight_epsilon", ro.epsilon},
      {"relight_bytes_per_frame", cache->entries() * 12},
      {"relight_device_bytes", cache->device_bytes()},
      {"relight_frame_seconds", median_frame},
      {"relight_fps", median_frame > 0 ? 1 / median_frame : 0.0},
      {"relight_rms_vs_brute_force", relight_rms},
      {"relight_pass1_seconds", pass1_s.empty() ? 0.0 : *std::min_element(pass1_s.begin(), pass1_s.end())},
      {"default_epsilon", default_eps},
      {"node_quadrature", quad},
      {"leaf_size", a.leaf},
      {"peak_rss_bytes", peak_rss_bytes()}};
  for (std::size_t k = 0; k < curve.size(); ++k)
    j["epsilon_curve"].push_back({{"epsilon", a.epsilons[k]}, {"seconds", curve[k].seconds}, {"rms", curve[k].rms},
                                  {"evaluations", curve[k].evaluations},
                                  {"speedup", base.first.seconds / curve[k].seconds}});
  for (const SweepRow& s : sweep)
    j["support_sweep"].push_back({{"size_mm", s.size_mm}, {"vertices", s.vertices},
                                  {"support_vertices", s.support_vertices}, {"brute_force_seconds", s.brute_s},
                                  {"hierarchy_seconds", s.hier_s}, {"speedup", s.speedup}, {"rms", s.rms},
                                  {"hierarchy_evaluations_per_vertex", s.evaluations_per_vertex}});
  if (a.json) {
    std::puts(j.dump(2).c_str());
    return;
  }
  fmt::print("device: {} (fp32 FMA peak {:.0f} GFLOP/s, copy {:.1f} GB/s)\n", ctx.device().device_name,
             peak.fma_gflops, peak.copy_gbps);
  fmt::print("mesh {}: {} vertices ({} input), extent {:.1f} mm, {:.0f} vertices in the support\n", a.mesh, N,
             rep.input_vertices, rep.extent_mm, double(base.first.evaluations) / N);
  fmt::print("surface {:.3f} s, octree {:.3f} s ({} nodes, {:.1f} MiB), pass 1 {:.3f} s\n", surface_s,
             pw.octree_seconds, pw.octree_nodes, double(pw.octree_bytes) / 1048576.0, p1.seconds);
  fmt::print("pass 2 brute force {:.3f} s ({} evaluations{})\n", base.first.seconds, base.first.evaluations,
             stride > 1 ? fmt::format(", timed on every {}th vertex", stride) : std::string());
  fmt::print("{:>10} {:>10} {:>10} {:>14} {:>10}\n", "epsilon", "seconds", "speedup", "evaluations", "RMS");
  for (std::size_t k = 0; k < curve.size(); ++k)
    fmt::print("{:>10g} {:>10.3f} {:>10.1f} {:>14} {:>10.5f}\n", a.epsilons[k], curve[k].seconds,
               base.first.seconds / curve[k].seconds, curve[k].evaluations, curve[k].rms);
  fmt::print("relighting at epsilon {:g} (3-point nodes): cut {:.3f} s, {} entries ({:.1f} MiB on the device); frame {:.4f} s = {:.1f} "
             "frames/s, RMS {:.5f} vs brute force (pass 1 {:.3f} s per frame, not included)\n",
             ro.epsilon, cache->build_seconds(), cache->entries(), double(cache->device_bytes()) / 1048576.0,
             median_frame, median_frame > 0 ? 1 / median_frame : 0.0, relight_rms,
             pass1_s.empty() ? 0.0 : *std::min_element(pass1_s.begin(), pass1_s.end()));
  fmt::print("{:>10} {:>10} {:>12} {:>12} {:>12} {:>12} {:>10} {:>10}\n", "size mm", "vertices", "in support",
             "evals/vertex", "brute s", "hierarchy s", "speedup", "RMS");
  for (const SweepRow& s : sweep)
    fmt::print("{:>10.1f} {:>10} {:>12.0f} {:>12.0f} {:>12.2f} {:>12.3f} {:>10.1f} {:>10.5f}\n", s.size_mm, s.vertices,
               s.support_vertices, s.evaluations_per_vertex, s.brute_s, s.hier_s, s.speedup, s.rms);
  fmt::print("peak memory {:.0f} MiB\n", double(peak_rss_bytes()) / 1048576.0);
}

}  // namespace

void add_bench_render(CLI::App& bench) {
  auto a = std::make_shared<BenchRenderArgs>();
  auto* cmd = bench.add_subcommand("render", "Renderer speed: pass 2 over epsilon, relighting frames/s, speedup vs support");
  cmd->add_option("--mesh", a->mesh, "Mesh (.glb/.gltf or procedural:<name>)")->capture_default_str();
  cmd->add_option("--model", a->model, "Model file (default: a synthetic 32x32, R = 8, T = 8 model)");
  cmd->add_option("--size-mm", a->size_mm, "Object size in mm (default: 10 window radii)")->check(CLI::PositiveNumber);
  cmd->add_option("--detail", a->detail, "Tessellation of a procedural mesh")->check(CLI::Range(0.01, 64.0));
  cmd->add_option("--epsilons", a->epsilons, "Epsilons of the error-vs-time curve")->delimiter(',');
  cmd->add_option("--sweep", a->sweep, "Object sizes relative to the default for the support sweep")->delimiter(',');
  cmd->add_option("--frames", a->frames, "Relighting frames")->check(CLI::Range(1, 10000))->capture_default_str();
  cmd->add_option("--brute-stride", a->brute_stride, "Time brute force on every k-th vertex (default: ~20k queries)")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--plot", a->plot, "Write the error-vs-time curve as a PNG plot");
  cmd->add_flag("--no-peak", a->no_peak, "Skip the device peak measurement");
  cmd->add_option("--relight-epsilon", a->relight_epsilon, "Epsilon of the relighting cut (default 0.2)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--leaf", a->leaf, "Octree leaf size")->check(CLI::Range(1, 64))->capture_default_str();
  cmd->add_flag("--quadrature", a->quadrature, "Whole nodes by the 3-point rule over their spread");
  cmd->add_flag("--json", a->json, "Machine-readable output");
  cmd->callback([a] { run_bench_render(*a); });
}

}  // namespace lucent::cli
