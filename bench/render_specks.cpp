// render_specks: where and why a measured rendering is brighter than a model's (docs/rendering.md,
// "Fig. 1 analog"). Brute-force pass 2 in the double reference (MaterialEval, pair_weight) of the
// sample and of a model on a mesh, per vertex, with the sample's bright-centre points listed.
// Usage: render_specks mesh.glb sample.exr model.exr [--lit] [--max-edge MM] [--top N] [--near X,Y,Z,R]
//   --lit: the key light of `lucent render` (pass 1 on the device), else uniform irradiance 1;
//   --near: only vertices within R mm of (X, Y, Z) (surface millimetres), e.g. to refine one speck.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <unordered_map>
#include <vector>

#include "lucent/context.hpp"
#include "lucent/io.hpp"
#include "lucent/mesh_io.hpp"
#include "lucent/model_io.hpp"
#include "lucent/render.hpp"
#include "render/material.hpp"
#include "render/pass2.hpp"
#include "render/surface.hpp"

using namespace lucent;
using namespace lucent::render;

namespace {

// Window albedo (sum of the window times pitch^2, channel c) of the data and of the model at m.
void albedos(const Sample& s, const MaterialEval& model, int c, int m, double* data, double* fit) {
  const int R = s.radius();
  double d = 0, f = 0;
  for (int dy = -R; dy <= R; ++dy)
    for (int dx = -R; dx <= R; ++dx) d += s.at(c, m, s.window().index(dx, dy)), f += model.profile(c, m, dx, dy);
  *data = d * s.pitch_mm() * s.pitch_mm(), *fit = f * s.pitch_mm() * s.pitch_mm();
}

// Sample points whose centre bin is over 5x the median centre (thin bright features), with their
// window albedo in the data and in the model (interior points: the whole window inside).
void bright_centres(const Sample& s, const MaterialEval& model) {
  const int W = s.width(), H = s.height(), R = s.radius(), c = 1;
  std::vector<double> centre(std::size_t(W) * H);
  for (int m = 0; m < W * H; ++m) centre[m] = s.at(c, m, s.window().index(0, 0));
  std::vector<double> sorted = centre;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double median = sorted[sorted.size() / 2];
  double a[2][2] = {{0, 0}, {0, 0}};
  int n[2] = {0, 0}, all = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const int m = y * W + x, b = centre[m] > 5 * median;
      all += b;
      if (x < R || y < R || x >= W - R || y >= H - R) continue;
      double d, f;
      albedos(s, model, c, m, &d, &f);
      a[b][0] += d, a[b][1] += f, ++n[b];
    }
  std::printf("green centre bin: median %.4f /mm^2; %d points over 5x (bright centres)\n", median, all);
  for (int b = 0; b < 2; ++b)
    if (n[b])
      std::printf("  %s interior points (%d): window albedo data %.4f model %.4f\n", b ? "bright-centre" : "other",
                  n[b], a[b][0] / n[b], a[b][1] / n[b]);
}

struct Grid {  // vertices hashed by cells of the support's size
  double h;
  std::unordered_multimap<long, std::uint32_t> cells;
  long key(Vec3 p) const {
    return long(std::floor(p.x / h)) * 73856093L ^ long(std::floor(p.y / h)) * 19349663L ^
           long(std::floor(p.z / h)) * 83492791L;
  }
  template <class F>
  void near(const Surface& s, Vec3 p, F f) const {
    for (int a = -1; a <= 1; ++a)
      for (int b = -1; b <= 1; ++b)
        for (int e = -1; e <= 1; ++e) {
          const auto r = cells.equal_range(key(Vec3{p.x + a * h, p.y + b * h, p.z + e * h}));
          for (auto it = r.first; it != r.second; ++it) {
            const Vec3 d = p - s.pos(it->second);
            if (dot(d, d) <= h * h) f(it->second);
          }
        }
  }
};

}  // namespace

int main(int argc, char** argv) try {
  if (argc < 4) {
    std::fprintf(stderr,
                 "usage: render_specks mesh.glb sample.exr model.exr [--lit] [--max-edge MM] [--top N] "
                 "[--near X,Y,Z,R]\n");
    return 2;
  }
  bool lit = false, near_only = false;
  int top = 12;
  MappingOptions mo;
  Vec3 probe{};
  double probe_r = 0;
  for (int i = 4; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--lit")) lit = true;
    if (!std::strcmp(argv[i], "--max-edge") && i + 1 < argc) mo.max_edge_mm = std::atof(argv[++i]);
    if (!std::strcmp(argv[i], "--top") && i + 1 < argc) top = std::atoi(argv[++i]);
    if (!std::strcmp(argv[i], "--near") && i + 1 < argc)
      near_only = std::sscanf(argv[++i], "%lf,%lf,%lf,%lf", &probe.x, &probe.y, &probe.z, &probe_r) == 4;
  }
  const Mesh mesh = read_gltf(argv[1]);
  const Sample smp = read_atlas(argv[2]);
  const Model mdl = read_model(argv[3]);
  const MaterialGeometry g = MaterialGeometry::of(smp);
  RenderMaterial rm, ro;
  rm.sample = &smp, ro.model = &mdl;
  const MaterialEval em(rm), eo(ro);
  bright_centres(smp, eo);

  const Surface s = build_surface(mesh, mo, g);
  const std::size_t n = s.size();
  std::vector<Rgbf> E(n, Rgbf{1, 1, 1});
  if (lit) {
    const Context ctx = Context::from_env();
    const Renderer r(ctx, mesh, mo, g);
    CameraOptions co;
    co.aspect = 4.0 / 3.0;
    E = r.irradiance(default_lights(), r.camera(co), kDefaultIor).irradiance;
  }
  Grid grid{support_mm(s, em), {}};
  for (std::uint32_t v = 0; v < n; ++v) grid.cells.emplace(grid.key(s.pos(v)), v);
  std::vector<std::array<double, 3>> M(n), O(n);
  std::vector<std::uint32_t> done;
  for (std::uint32_t o = 0; o < n; ++o) {
    const Vec3 dp = s.pos(o) - probe;
    if (near_only && dot(dp, dp) > probe_r * probe_r) continue;
    done.push_back(o);
    M[o] = O[o] = {0, 0, 0};
    grid.near(s, s.pos(o), [&](std::uint32_t j) {
      const Rgbd a = pair_weight(s, em, j, s.pos(j), o), b = pair_weight(s, eo, j, s.pos(j), o);
      for (int c = 0; c < 3; ++c) M[o][c] += a[c] * s.area[j] * E[j][c], O[o][c] += b[c] * s.area[j] * E[j][c];
    });
  }
  auto excess = [&](std::uint32_t v) { return std::max({M[v][0] - O[v][0], M[v][1] - O[v][1], M[v][2] - O[v][2]}); };
  std::sort(done.begin(), done.end(), [&](auto a, auto b) { return excess(a) > excess(b); });
  std::vector<double> ratios;
  for (auto v : done) ratios.push_back(M[v][1] / std::max(1e-30, O[v][1]));
  std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
  std::printf("%zu vertices (%zu evaluated), %s irradiance; green measured / model: median %.3f\n", n, done.size(),
              lit ? "key-light" : "uniform", ratios[ratios.size() / 2]);
  const int W = g.width;
  for (int k = 0; k < top && k < int(done.size()); ++k) {
    const auto v = done[std::size_t(k)];
    const int m = s.material[v];
    std::printf(
        "v %u at (%.2f %.2f %.2f) material (%d,%d) centre bin %.3f: measured %.4f %.4f %.4f model %.4f %.4f "
        "%.4f (green x%.3f)\n",
        v, s.pos(v).x, s.pos(v).y, s.pos(v).z, m % W, m / W, smp.at(1, m, smp.window().index(0, 0)), M[v][0], M[v][1],
        M[v][2], O[v][0], O[v][1], O[v][2], M[v][1] / O[v][1]);
  }
  if (done.empty()) return 0;
  const auto o = done[0];
  struct Term {
    double w;
    std::uint32_t j;
  };
  std::vector<Term> terms;
  grid.near(s, s.pos(o), [&](std::uint32_t j) {
    const double w = pair_weight(s, em, j, s.pos(j), o)[1] - pair_weight(s, eo, j, s.pos(j), o)[1];
    terms.push_back({w * s.area[j] * E[j][1], j});
  });
  std::sort(terms.begin(), terms.end(), [](Term a, Term b) { return a.w > b.w; });
  std::printf("vertex %u: the largest green terms of (measured - model) x area x E:\n", o);
  for (std::size_t q = 0; q < 6 && q < terms.size(); ++q) {
    const auto j = terms[q].j;
    double sx, sy, ox, oy;
    const Vec3 d = s.pos(o) - s.pos(j);
    plane_offset(s.tangent[j], s.bitangent[j], d, 1 / g.pitch_mm, &sx, &sy);
    plane_offset(s.tangent[o], s.bitangent[o], -d, 1 / g.pitch_mm, &ox, &oy);
    const int mj = s.material[j], mv = s.material[o];
    std::printf(
        "  j %u %.3f mm: (%d,%d) at (%.2f,%.2f) data %.4f model %.4f | (%d,%d) at (%.2f,%.2f) data %.4f model "
        "%.4f | %.3g\n",
        j, length(d), mj % W, mj / W, sx, sy, em.measured(1, mj, sx, sy), eo.profile(1, mj, sx, sy), mv % W, mv / W, ox,
        oy, em.measured(1, mv, ox, oy), eo.profile(1, mv, ox, oy), terms[q].w);
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "render_specks: %s\n", e.what());
  return 1;
}
