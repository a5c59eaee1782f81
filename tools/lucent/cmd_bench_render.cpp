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
#include <cstdlib>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "host_peak.hpp"
#include "io/output_guard.hpp"
#include "lucent/bench.hpp"
#include "lucent/image.hpp"
#include "lucent/model_io.hpp"
#include "render_setup.hpp"

namespace lucent::cli {

namespace {

struct BenchRenderArgs {
  std::string mesh = "procedural:knot", model, plot, mapping = "auto";
  double size_mm = 0, detail = 1;
  std::vector<double> epsilons{0.005, 0.01, 0.02, 0.05, 0.1, 0.2};
  std::vector<double> sweep{1.0, 0.7, 0.5, 0.35};                   ///< object sizes relative to the default
  std::vector<double> sweep_epsilons{IntegratorOptions{}.epsilon};  ///< epsilons at each sweep size
  int frames = 20, brute_stride = 0;
  bool json = false, no_peak = false, quadrature = false, sweep_only = false, no_average = false, subset = false,
       window_edges = false, area_cut = false;
  int leaf = 8;
  double relight_epsilon = -1, relight_walk_epsilon = 0;
  bool relight_quadrature = false;
};

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// CPU seconds this process has used (PoCL's worker threads included): on a shared, loaded machine
// the ratio of two runs' CPU seconds is a steadier speedup than the ratio of their wall times.
double cpu_now() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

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

// The 1-minute load average of the machine (the benchmark's figures move with it).
double load_average() {
  double l[1] = {0};
  return getloadavg(l, 1) == 1 ? l[0] : -1.0;
}

// Relative RMS over the vertices a strided brute force evaluated (every stride-th in octree
// order is not known here, so compare where the reference is non-zero or was computed).
double rms_on(const std::vector<Rgbf>& a, const std::vector<Rgbf>& ref, const std::vector<char>& mask) {
  double num = 0, den = 0;
  for (std::size_t v = 0; v < a.size(); ++v) {
    if (!mask[v]) continue;
    for (int c = 0; c < 3; ++c)
      num += double(a[v][c] - ref[v][c]) * (a[v][c] - ref[v][c]), den += double(ref[v][c]) * ref[v][c];
  }
  return den > 0 ? std::sqrt(num / den) : 0.0;
}

// The error where the light is weak: relative RMS over the dimmer half of the compared vertices
// (by the reference's luminance), and the 95th percentile of the per-vertex relative error of the
// luminance (vertices with a reference above 1e-6 of the brightest), so that a criterion that
// spends fewer evaluations where the light is weak shows what it costs there.
struct DimError {
  double rms_dim = 0, p95 = 0;
};
DimError dim_error(const std::vector<Rgbf>& a, const std::vector<Rgbf>& ref, const std::vector<char>& mask) {
  auto lum = [](const Rgbf& v) { return 0.2126 * v[0] + 0.7152 * v[1] + 0.0722 * v[2]; };
  std::vector<std::size_t> idx;
  double top = 0;
  for (std::size_t v = 0; v < a.size(); ++v)
    if (mask[v]) idx.push_back(v), top = std::max(top, lum(ref[v]));
  std::sort(idx.begin(), idx.end(), [&](std::size_t x, std::size_t y) { return lum(ref[x]) < lum(ref[y]); });
  std::vector<char> dim(a.size(), 0);
  for (std::size_t k = 0; k < idx.size() / 2; ++k) dim[idx[k]] = 1;
  std::vector<double> rel;
  for (std::size_t v : idx)
    if (lum(ref[v]) > 1e-6 * top) rel.push_back(std::fabs(lum(a[v]) - lum(ref[v])) / lum(ref[v]));
  DimError e;
  e.rms_dim = rms_on(a, ref, dim);
  if (!rel.empty()) {
    const std::size_t k = std::min(rel.size() - 1, std::size_t(0.95 * double(rel.size())));
    std::nth_element(rel.begin(), rel.begin() + std::ptrdiff_t(k), rel.end());
    e.p95 = rel[k];
  }
  return e;
}

struct Run {
  double seconds = 0, rms = 0;
  DimError dim;
  std::size_t evaluations = 0;
  double cpu = 0;  ///< CPU seconds
};

struct SweepRow {
  double epsilon = 0, size_mm = 0, support_vertices = 0, brute_s = 0, hier_s = 0, speedup = 0, rms = 0, cpu_speedup = 0;
  std::size_t vertices = 0;
  double evaluations_per_vertex = 0;
  double brute_cpu = 0, hier_cpu = 0;  ///< CPU seconds
  DimError dim;
};

// The hierarchy's options of a run.
IntegratorOptions hier_options(const BenchRenderArgs& a, double eps, int stride) {
  IntegratorOptions h;
  h.epsilon = eps;
  h.node_quadrature = a.quadrature;
  h.leaf_size = a.leaf;
  h.material_average = !a.no_average;
  h.window_edges = a.window_edges;
  h.power_cut = !a.area_cut;
  h.query_stride = a.subset ? stride : 1;
  return h;
}

// The hierarchy at eps against a brute-force result; --subset: on its queries only, seconds x stride.
Run hier_run(const BenchRenderArgs& a, Renderer& r, const RenderMaterial& m, const std::vector<Rgbf>& E,
             const CameraFrame& cam, double eps, int stride, const std::vector<Rgbf>& brute,
             const std::vector<char>& mask) {
  const IntegratorOptions h = hier_options(a, eps, stride);
  const double c0 = cpu_now();
  const Pass2Result ph = r.integrate(m, E, h, cam, kDefaultIor);
  const double k = h.query_stride;
  const double cpu = (cpu_now() - c0) * k;
  return {ph.seconds * k, rms_on(ph.exitance, brute, mask), dim_error(ph.exitance, brute, mask),
          std::size_t(double(ph.evaluations) * k), cpu};
}

// Brute force (on every stride-th query) and the hierarchy at epsilon on one renderer.
std::pair<Run, Run> compare(const BenchRenderArgs& a, Renderer& r, const RenderMaterial& m, const std::vector<Rgbf>& E,
                            const CameraFrame& cam, double eps, int stride, std::vector<Rgbf>* brute_out,
                            std::vector<char>* mask_out) {
  IntegratorOptions b;
  b.method = Integrator::BruteForce;
  b.query_stride = stride;
  double c0 = cpu_now();
  const Pass2Result pb = r.integrate(m, E, b, cam, kDefaultIor);
  const double cb = cpu_now() - c0;
  std::vector<char> mask(E.size());
  for (std::size_t v = 0; v < E.size(); ++v) mask[v] = pb.exitance[v][0] + pb.exitance[v][1] + pb.exitance[v][2] > 0;
  Run rb{pb.seconds * stride, 0, {}, pb.evaluations * std::size_t(stride), cb * stride};
  Run rh = hier_run(a, r, m, E, cam, eps, stride, pb.exitance, mask);
  if (brute_out) *brute_out = pb.exitance;
  if (mask_out) *mask_out = mask;
  return {rb, rh};
}

// Everything one run measures.
struct Result {
  PeakResult peak;
  SurfaceReport rep;
  double surface_s = 0;
  Pass1Result p1;
  Pass2Result warm;
  int stride = 1;
  std::pair<Run, Run> base;
  std::vector<Run> curve;
  double relight_build_s = 0, median_frame = 0, relight_rms = 0, pass1_frame = 0, relight_eps = 0, frame_cpu = 0,
         relight_walk_eps = 0;
  std::size_t relight_entries = 0, relight_bytes = 0;
  std::vector<SweepRow> sweep;
};

struct Setup {
  const BenchRenderArgs& a;
  const Context& ctx;
  const Mesh& mesh;
  const RenderMaterial& mat;
  MaterialGeometry g;
  std::vector<Light> lights = default_lights();
  IntegratorOptions warm;
};

// Relighting: the cut cached; the key light turns around the object; one frame against brute force.
void bench_relight(const Setup& st, Renderer& r, const CameraFrame& cam, Result& res) {
  IntegratorOptions ro = relight_options();
  if (st.a.relight_epsilon >= 0) ro.cut_epsilon = st.a.relight_epsilon;
  if (st.a.relight_walk_epsilon > 0) ro.epsilon = st.a.relight_walk_epsilon;
  ro.node_quadrature = st.a.relight_quadrature;
  ro.material_average = ro.material_average && !st.a.no_average;
  ro.leaf_size = st.a.leaf;
  auto cache = r.relight_cache(st.mat, ro);
  std::vector<double> frame_s, pass1_s, frame_cpu;
  for (int f = 0; f < st.a.frames; ++f) {
    std::vector<Light> L = st.lights;
    const double ang = 6.283185307179586 * f / std::max(1, st.a.frames);
    L[0].camera_relative = false;
    L[0].direction = {std::cos(ang) * 0.8, 0.6, std::sin(ang) * 0.8};
    const Pass1Result p = r.irradiance(L, cam, kDefaultIor);
    double sec = 0;
    const double c0 = cpu_now();
    const auto M = cache->exitance(p.irradiance, &sec);
    frame_cpu.push_back(cpu_now() - c0);
    pass1_s.push_back(p.seconds);
    frame_s.push_back(sec);
    if (f != st.a.frames / 2) continue;
    IntegratorOptions b;
    b.method = Integrator::BruteForce;
    b.query_stride = res.stride;
    const Pass2Result pb = r.integrate(st.mat, p.irradiance, b, cam, kDefaultIor);
    std::vector<char> mk(pb.exitance.size());
    for (std::size_t v = 0; v < mk.size(); ++v) mk[v] = pb.exitance[v][0] + pb.exitance[v][1] + pb.exitance[v][2] > 0;
    res.relight_rms = rms_on(M, pb.exitance, mk);
  }
  std::sort(frame_s.begin(), frame_s.end());
  std::sort(frame_cpu.begin(), frame_cpu.end());
  res.median_frame = frame_s.empty() ? 0 : frame_s[frame_s.size() / 2];
  res.frame_cpu = frame_cpu.empty() ? 0 : frame_cpu[frame_cpu.size() / 2];
  res.pass1_frame = pass1_s.empty() ? 0 : *std::min_element(pass1_s.begin(), pass1_s.end());
  res.relight_build_s = cache->build_seconds();
  res.relight_entries = cache->entries();
  res.relight_bytes = cache->device_bytes();
  res.relight_eps = ro.cut_epsilon;
  res.relight_walk_eps = ro.epsilon;
}

// Speedup against the vertices inside the support: the object shrinks, the support stays; one
// brute force per size, the hierarchy at every sweep epsilon.
void bench_sweep(const Setup& st, double extent_mm, Result& res) {
  for (double f : st.a.sweep) {
    MappingOptions m2;
    m2.mode = mapping_mode_from_string(st.a.mapping);
    m2.fit_size_mm = extent_mm * f;
    Renderer r2(st.ctx, st.mesh, m2, st.g);
    const CameraFrame c2 = r2.camera({});
    const auto E2 = r2.irradiance(st.lights, c2, kDefaultIor).irradiance;
    r2.integrate(st.mat, E2, st.warm, c2, kDefaultIor);
    std::vector<Rgbf> brute;
    std::vector<char> mask;
    const double eps0 = st.a.sweep_epsilons.front();
    const auto [rb, rh0] = compare(st.a, r2, st.mat, E2, c2, eps0, res.stride, &brute, &mask);
    const double n = double(r2.report().vertices);
    for (double eps : st.a.sweep_epsilons) {
      const Run rh = eps == eps0 ? rh0 : hier_run(st.a, r2, st.mat, E2, c2, eps, res.stride, brute, mask);
      res.sweep.push_back({eps, m2.fit_size_mm, double(rb.evaluations) / n, rb.seconds, rh.seconds,
                           rb.seconds / rh.seconds, rh.rms, rb.cpu / rh.cpu, r2.report().vertices,
                           double(rh.evaluations) / n, rb.cpu, rh.cpu, rh.dim});
    }
  }
}

// The error-vs-time curve in CPU seconds (both cores; wall seconds on a shared machine move with
// the load), with brute force as a vertical line (its RMS is 0, which a log axis cannot show) and
// the 1% target as a horizontal one.
void write_plot(const BenchRenderArgs& a, const Result& res, OutputSet& outs) {
  PlotSeries s;
  s.name = "hierarchy, epsilon " + fmt::format("{:g} (right) .. {:g} (left)", a.epsilons.front(), a.epsilons.back());
  double lo = 1, hi = 0.01, left = res.base.first.cpu;
  for (const Run& c : res.curve) {
    s.x.push_back(c.cpu), s.y.push_back(std::max(c.rms, 1e-6));
    lo = std::min(lo, s.y.back()), hi = std::max(hi, s.y.back()), left = std::min(left, c.cpu);
  }
  PlotSeries b;
  b.name = fmt::format("brute force: {:.0f} CPU s (the reference)", res.base.first.cpu);
  b.x = {res.base.first.cpu, res.base.first.cpu};
  b.y = {lo / 2, hi * 2};
  b.color = {0.85f, 0.33f, 0.1f};
  b.markers = false;
  PlotSeries t;
  t.name = "1% RMS (the target)";
  t.x = {left / 1.5, res.base.first.cpu * 1.5};
  t.y = {0.01, 0.01};
  t.color = {0.5f, 0.5f, 0.5f};
  t.markers = false;
  PlotOptions po;
  const double n = double(res.rep.vertices);
  po.title = fmt::format("pass 2: {} vertices, {:.0f} in the support", res.rep.vertices,
                         double(res.base.first.evaluations) / n);
  po.x_label = "CPU seconds of pass 2";
  po.y_label = "relative RMS vs brute force";
  po.log_x = po.log_y = true;
  write_png(outs.stage(a.plot), plot({s, b, t}, po), PngOptions{8, false, 1.0});
  outs.commit();
}

nlohmann::json to_json(const BenchRenderArgs& a, const Context& ctx, const MaterialGeometry& g, const Result& r) {
  const double n = double(r.rep.vertices);
  const double frame_bytes = double(r.relight_entries) * 12;
  nlohmann::json j = {
      {"benchmark", "render"},
      {"device", ctx.device().device_name},
      {"peak_fma_gflops", r.peak.fma_gflops},
      {"peak_copy_gbps", r.peak.copy_gbps},
      {"mesh", a.mesh},
      {"model", a.model.empty() ? "synthetic 32x32 R 8 T 8" : a.model},
      {"input_vertices", r.rep.input_vertices},
      {"vertices", r.rep.vertices},
      {"extent_mm", r.rep.extent_mm},
      {"support_mm", std::sqrt(2.0) * (g.radius + 0.5) * g.pitch_mm},
      {"support_vertices", double(r.base.first.evaluations) / n},
      {"surface_seconds", r.surface_s},
      {"octree_seconds", r.warm.octree_seconds},
      {"octree_nodes", r.warm.octree_nodes},
      {"octree_bytes", r.warm.octree_bytes},
      {"pass1_seconds", r.p1.seconds},
      {"brute_force_seconds", r.base.first.seconds},
      {"brute_force_evaluations", r.base.first.evaluations},
      {"brute_force_stride", r.stride},
      {"default_epsilon", IntegratorOptions{}.epsilon},
      {"node_quadrature", a.quadrature},
      {"material_average", !a.no_average},
      {"power_cut", !a.area_cut},
      {"node_material_bytes", r.warm.node_material_bytes},
      {"node_material_seconds", r.warm.node_material_seconds},
      {"hierarchy_on_brute_force_subset", a.subset},
      {"load_average_1min", load_average()},
      {"leaf_size", a.leaf},
      {"relight_cut_epsilon", r.relight_eps},
      {"relight_walk_epsilon", r.relight_walk_eps},
      {"relight_cache_seconds", r.relight_build_s},
      {"relight_entries", r.relight_entries},
      {"relight_device_bytes", r.relight_bytes},
      {"relight_bytes_per_frame", frame_bytes},
      {"relight_frame_seconds", r.median_frame},
      {"relight_fps", r.median_frame > 0 ? 1 / r.median_frame : 0.0},
      {"relight_gbps", r.median_frame > 0 ? frame_bytes / r.median_frame * 1e-9 : 0.0},
      {"relight_fraction_of_copy_peak",
       r.median_frame > 0 && r.peak.copy_gbps > 0 ? frame_bytes / r.median_frame * 1e-9 / r.peak.copy_gbps : 0.0},
      {"relight_rms_vs_brute_force", r.relight_rms},
      {"relight_pass1_seconds", r.pass1_frame},
      {"relight_frame_cpu_seconds", r.frame_cpu},
      {"relight_fps_idle_estimate", r.frame_cpu > 0 ? double(ctx.device().compute_units) / r.frame_cpu : 0.0},
      {"brute_force_cpu_seconds", r.base.first.cpu},
      {"peak_rss_bytes", peak_rss_bytes()}};
  for (std::size_t k = 0; k < r.curve.size(); ++k)
    j["epsilon_curve"].push_back({{"epsilon", a.epsilons[k]},
                                  {"seconds", r.curve[k].seconds},
                                  {"rms", r.curve[k].rms},
                                  {"rms_dim_half", r.curve[k].dim.rms_dim},
                                  {"relative_error_p95", r.curve[k].dim.p95},
                                  {"evaluations", r.curve[k].evaluations},
                                  {"cpu_seconds", r.curve[k].cpu},
                                  {"speedup", r.base.first.seconds / r.curve[k].seconds},
                                  {"cpu_speedup", r.base.first.cpu / r.curve[k].cpu}});
  for (const SweepRow& s : r.sweep)
    j["support_sweep"].push_back({{"epsilon", s.epsilon},
                                  {"brute_force_cpu_seconds", s.brute_cpu},
                                  {"hierarchy_cpu_seconds", s.hier_cpu},
                                  {"size_mm", s.size_mm},
                                  {"vertices", s.vertices},
                                  {"support_vertices", s.support_vertices},
                                  {"brute_force_seconds", s.brute_s},
                                  {"hierarchy_seconds", s.hier_s},
                                  {"speedup", s.speedup},
                                  {"cpu_speedup", s.cpu_speedup},
                                  {"rms", s.rms},
                                  {"rms_dim_half", s.dim.rms_dim},
                                  {"relative_error_p95", s.dim.p95},
                                  {"hierarchy_evaluations_per_vertex", s.evaluations_per_vertex}});
  return j;
}

void print_table(const BenchRenderArgs& a, const Context& ctx, const Result& r) {
  const double n = double(r.rep.vertices);
  fmt::print("device: {} (fp32 FMA peak {:.0f} GFLOP/s, copy {:.1f} GB/s, measured in this run)\n",
             ctx.device().device_name, r.peak.fma_gflops, r.peak.copy_gbps);
  fmt::print("mesh {}: {} vertices ({} input), extent {:.1f} mm, {:.0f} vertices in the support\n", a.mesh,
             r.rep.vertices, r.rep.input_vertices, r.rep.extent_mm, double(r.base.first.evaluations) / n);
  fmt::print("surface {:.3f} s, octree {:.3f} s ({} nodes, {:.1f} MiB), pass 1 {:.3f} s\n", r.surface_s,
             r.warm.octree_seconds, r.warm.octree_nodes, double(r.warm.octree_bytes) / 1048576.0, r.p1.seconds);
  fmt::print("pass 2 brute force {:.3f} s ({} evaluations{})\n", r.base.first.seconds, r.base.first.evaluations,
             r.stride > 1 ? fmt::format(", timed on every {}th vertex", r.stride) : std::string());
  fmt::print("{:>10} {:>10} {:>10} {:>12} {:>14} {:>10}\n", "epsilon", "seconds", "speedup", "CPU speedup",
             "evaluations", "RMS");
  for (std::size_t k = 0; k < r.curve.size(); ++k)
    fmt::print("{:>10g} {:>10.3f} {:>10.1f} {:>12.1f} {:>14} {:>10.5f}\n", a.epsilons[k], r.curve[k].seconds,
               r.base.first.seconds / r.curve[k].seconds, r.base.first.cpu / r.curve[k].cpu, r.curve[k].evaluations,
               r.curve[k].rms);
  const double fps = r.median_frame > 0 ? 1 / r.median_frame : 0.0;
  fmt::print(
      "relighting (entries on the cut at {:g}): built in {:.3f} s, {} entries ({:.1f} MiB on the device); "
      "frame {:.4f} s = {:.1f} frames/s ({:.1f} GB/s; {:.4f} CPU s), RMS {:.5f} vs brute force (pass 1 {:.3f} "
      "s, not included)\n",
      r.relight_eps, r.relight_build_s, r.relight_entries, double(r.relight_bytes) / 1048576.0, r.median_frame, fps,
      double(r.relight_entries) * 12 * fps * 1e-9, r.frame_cpu, r.relight_rms, r.pass1_frame);
  fmt::print("{:>8} {:>8} {:>9} {:>11} {:>12} {:>10} {:>10} {:>10} {:>10} {:>8} {:>11} {:>9} {:>9} {:>9}\n", "size mm",
             "epsilon", "vertices", "in support", "evals/vertex", "brute s", "hier s", "brute CPU", "hier CPU",
             "speedup", "CPU speedup", "RMS", "dim RMS", "p95");
  for (const SweepRow& s : r.sweep)
    fmt::print(
        "{:>8.1f} {:>8g} {:>9} {:>11.0f} {:>12.0f} {:>10.2f} {:>10.3f} {:>10.2f} {:>10.3f} {:>8.1f} {:>11.1f} "
        "{:>9.5f} {:>9.5f} {:>9.5f}\n",
        s.size_mm, s.epsilon, s.vertices, s.support_vertices, s.evaluations_per_vertex, s.brute_s, s.hier_s,
        s.brute_cpu, s.hier_cpu, s.speedup, s.cpu_speedup, s.rms, s.dim.rms_dim, s.dim.p95);
  fmt::print("node material averages {:.1f} MiB, built in {:.3f} s; load average {:.2f}\n",
             double(r.warm.node_material_bytes) / 1048576.0, r.warm.node_material_seconds, load_average());
  fmt::print("peak memory {:.0f} MiB\n", double(peak_rss_bytes()) / 1048576.0);
}

void run_bench_render(const BenchRenderArgs& a) {
  OutputSet outs;
  if (!a.plot.empty()) outs.output(a.plot, "--plot");
  if (!a.model.empty()) outs.input(a.model, "--model");
  outs.check();
  const Context ctx = Context::from_env();
  Result res;
  res.peak = a.no_peak ? PeakResult{} : measure_peak(ctx, 3, true);
  std::vector<std::string> warnings;
  const Mesh mesh = load_mesh(a.mesh, a.detail, &warnings);
  const Model model = a.model.empty() ? synthetic_model() : read_model(a.model);
  const RenderMaterial mat{nullptr, &model, "ours"};
  Setup st{a, ctx, mesh, mat, MaterialGeometry::of(model), default_lights(), IntegratorOptions{}};
  st.warm.leaf_size = a.leaf;
  st.warm.epsilon = 1e6;  // builds the octree and the kernel, evaluates little
  MappingOptions mo;
  mo.mode = mapping_mode_from_string(a.mapping);
  mo.fit_size_mm = a.size_mm;
  const double t0 = now();
  Renderer r(ctx, mesh, mo, st.g);
  res.surface_s = now() - t0;
  res.rep = r.report();
  const CameraFrame cam = r.camera({});
  r.irradiance(st.lights, cam, kDefaultIor);  // warm-up: kernel build
  res.p1 = r.irradiance(st.lights, cam, kDefaultIor);
  res.warm = r.integrate(mat, res.p1.irradiance, st.warm, cam, kDefaultIor);
  res.stride = a.brute_stride > 0 ? a.brute_stride : std::max(1, int(res.rep.vertices) / 20000);
  // The error-vs-time curve over epsilon, against one brute-force run.
  std::vector<Rgbf> brute;
  std::vector<char> mask;
  if (!a.sweep_only) {
    res.base = compare(a, r, mat, res.p1.irradiance, cam, a.epsilons[0], res.stride, &brute, &mask);
    for (double eps : a.epsilons)
      res.curve.push_back(hier_run(a, r, mat, res.p1.irradiance, cam, eps, res.stride, brute, mask));
    bench_relight(st, r, cam, res);
  }
  bench_sweep(st, res.rep.extent_mm, res);
  if (!a.plot.empty()) write_plot(a, res, outs);
  if (a.json)
    std::puts(to_json(a, ctx, st.g, res).dump(2).c_str());
  else
    print_table(a, ctx, res);
}

}  // namespace

void add_bench_render(CLI::App& bench) {
  auto a = std::make_shared<BenchRenderArgs>();
  auto* cmd =
      bench.add_subcommand("render", "Renderer speed: pass 2 over epsilon, relighting frames/s, speedup vs support");
  cmd->add_option("--mesh", a->mesh, "Mesh (.glb/.gltf or procedural:<name>)")->capture_default_str();
  cmd->add_option("--mapping", a->mapping, "Mapping: auto (UV when the mesh has them), uv, planar, triplanar")
      ->capture_default_str();
  cmd->add_option("--model", a->model, "Model file (default: a synthetic 32x32, R = 8, T = 8 model)");
  cmd->add_option("--size-mm", a->size_mm, "Object size in mm (default: 10 window radii)")->check(CLI::PositiveNumber);
  cmd->add_option("--detail", a->detail, "Tessellation of a procedural mesh")->check(CLI::Range(0.01, 64.0));
  cmd->add_option("--epsilons", a->epsilons, "Epsilons of the error-vs-time curve")->delimiter(',');
  cmd->add_option("--sweep", a->sweep, "Object sizes relative to the default for the support sweep")->delimiter(',');
  cmd->add_option("--sweep-epsilons", a->sweep_epsilons, "Epsilons at every sweep size (default: the default epsilon)")
      ->delimiter(',');
  cmd->add_flag("--sweep-only", a->sweep_only, "Only the support sweep (no epsilon curve, no relighting)");
  cmd->add_flag("--window-edges", a->window_edges, "Descend nodes that cover the window's edge");
  cmd->add_flag("--area-cut", a->area_cut, "Open nodes by area / dist^2 alone (Jensen & Buhler), not by their light");
  cmd->add_flag("--no-average", a->no_average,
                "Nodes used whole keep their representative's material point (the relighting cache always does)");
  cmd->add_flag("--subset", a->subset,
                "Run the hierarchy on the brute force's query subset too (a quick estimate: seconds x stride)");
  cmd->add_option("--frames", a->frames, "Relighting frames")->check(CLI::Range(1, 10000))->capture_default_str();
  cmd->add_option("--brute-stride", a->brute_stride, "Time brute force on every k-th vertex (default: ~20k queries)")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--plot", a->plot, "Write the error-vs-time curve as a PNG plot");
  cmd->add_flag("--no-peak", a->no_peak, "Skip the device peak measurement");
  cmd->add_option("--relight-epsilon", a->relight_epsilon,
                  "cut_epsilon of the relighting cache (default 0.15; 0: none)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--relight-walk-epsilon", a->relight_walk_epsilon, "epsilon of the relighting walk (default 0.05)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--relight-quadrature", a->relight_quadrature, "3-point node rule in the relighting walk");
  cmd->add_option("--leaf", a->leaf, "Octree leaf size")->check(CLI::Range(1, 64))->capture_default_str();
  cmd->add_flag("--quadrature", a->quadrature, "Whole nodes by the 3-point rule over their spread");
  cmd->add_flag("--json", a->json, "Machine-readable output");
  cmd->callback([a] { run_bench_render(*a); });
}

}  // namespace lucent::cli
