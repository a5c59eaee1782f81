// Kernel-vs-CPU-reference tests of the renderer: irradiance.cl (every light type, shadows, Fresnel)
// against the double reference, the BVH against testing every triangle, integrate.cl (every
// material kind, edited models, brute force and hierarchical) against the double walk, the walk
// against the all-pairs sum, and the relighting cache against a direct integration.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "lucent/render.hpp"
#include "render/bvh.hpp"
#include "render/node_material.hpp"
#include "render/pass2.hpp"
#include "render_support.hpp"
#include "support.hpp"

using namespace lucent;

namespace {

// Worst |a - b| / (|b| + floor) per channel, floor = 1e-3 of the largest |b|.
double worst_relative(const std::vector<Rgbf>& a, const std::vector<std::array<double, 3>>& b) {
  double big = 0, worst = 0;
  for (const auto& v : b)
    for (double x : v) big = std::max(big, std::fabs(x));
  for (std::size_t i = 0; i < b.size(); ++i)
    for (int c = 0; c < 3; ++c)
      worst = std::max(worst, std::fabs(a[i][c] - b[i][c]) / (std::fabs(b[i][c]) + 1e-3 * big));
  return worst;
}

// Fraction of vertices with a channel off by more than tol relative (floor 1e-3 of the largest).
double fraction_off(const std::vector<Rgbf>& a, const std::vector<std::array<double, 3>>& b, double tol) {
  double big = 0;
  for (const auto& v : b)
    for (double x : v) big = std::max(big, std::fabs(x));
  std::size_t off = 0;
  for (std::size_t i = 0; i < b.size(); ++i)
    for (int c = 0; c < 3; ++c)
      if (std::fabs(a[i][c] - b[i][c]) > tol * (std::fabs(b[i][c]) + 1e-3 * big)) {
        ++off;
        break;
      }
  return double(off) / double(b.size());
}

// A torus with a sphere floating above it: self-shadowing and a cast shadow.
Mesh blocker_scene() {
  Mesh m = procedural_mesh("torus", 0.15);
  Mesh ball = procedural_mesh("sphere", 0.05);
  const auto base = std::uint32_t(m.vertex_count());
  for (auto p : ball.positions) m.positions.push_back({0.3f * p.x, 0.3f * p.y, 0.3f * p.z + 1.0f});
  m.normals.insert(m.normals.end(), ball.normals.begin(), ball.normals.end());
  m.uvs.insert(m.uvs.end(), ball.uvs.begin(), ball.uvs.end());
  for (auto t : ball.triangles) m.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  return m;
}

std::vector<Light> every_light() {
  std::vector<Light> L(6);
  L[0].type = LightType::Directional, L[0].direction = {0.3, 0.2, 1}, L[0].color = {1, 0.8, 0.6};
  L[1].type = LightType::Point, L[1].position = {0.5, -0.4, 2.5}, L[1].intensity = 0.5;
  L[2].type = LightType::Spot, L[2].position = {-1, 1, 2}, L[2].cone_deg = 20, L[2].falloff_deg = 10;
  L[3].type = LightType::Stripe, L[3].position = {0.2, 0.1, 3}, L[3].period_mm = 1.5, L[3].orientation_deg = 30;
  L[4].type = LightType::Back, L[4].intensity = 0.7;
  L[5].type = LightType::Ambient, L[5].direction = {0, 0, 1}, L[5].intensity = 0.1;
  return L;
}

// The largest relative difference, over the queries and channels, between integrate.cl's
// eval_pairs and MaterialEval::pair for the material rm.
double worst_pair_error(const RenderMaterial& rm, const std::vector<render::PairQuery>& q) {
  const render::MaterialEval ev(rm);
  const auto dev = render::device_pairs(test::context(), rm, q);
  double worst = 0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    const auto ref = ev.pair(q[i].ms, q[i].dsx, q[i].dsy, q[i].mo, q[i].dqx, q[i].dqy);
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::fabs(dev[i][c] - ref[c]) / (ref[c] + 1e-3));
  }
  return worst;
}

}  // namespace

TEST_CASE("render kernels: the BVH finds exactly the hits of testing every triangle", "[render][kernel]") {
  const Mesh m = blocker_scene();
  const render::Bvh bvh = render::build_bvh(m);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  int hits = 0;
  for (int k = 0; k < 3000; ++k) {
    const render::Vec3 o{u(rng), u(rng), u(rng) + 0.5}, d = render::normalize(render::Vec3{u(rng), u(rng), u(rng)});
    const double tmax = k % 2 ? 1e300 : 1.0;
    const bool a = render::occluded(bvh, m, o, d, 1e-9, tmax), b = render::occluded_brute(m, o, d, 1e-9, tmax);
    REQUIRE(a == b);
    hits += a;
  }
  CHECK(hits > 300);
  CHECK(hits < 2700);
}

TEST_CASE("render kernels: irradiance.cl matches the double reference for every light type", "[render][kernel]") {
  const Model mat = test::homogeneous_model(ModelKind::Ours, 8, 2, 0.25, 0.8, 1.0);
  Renderer r(test::context(), blocker_scene(), {}, MaterialGeometry::of(mat));
  const CameraFrame cam = r.camera({});
  const auto lights = every_light();
  const Pass1Result dev = r.irradiance(lights, cam, 1.4);
  const auto ref = r.irradiance_reference(lights, cam, 1.4);
  REQUIRE(dev.irradiance.size() == ref.size());
  // Tolerance: float vs double per vertex 1e-4 relative; a ray grazing an edge may flip its
  // shadow decision in float, and a vertex on a stripe edge its stripe: at most 0.5% of vertices.
  std::size_t off = 0;
  double peak = 0;
  for (const auto& v : ref) peak = std::max({peak, v[0], v[1], v[2]});
  for (std::size_t i = 0; i < ref.size(); ++i)
    for (int c = 0; c < 3; ++c)
      if (std::fabs(dev.irradiance[i][c] - ref[i][c]) > 1e-4 * (ref[i][c] + 1e-3 * peak)) {
        ++off;
        break;
      }
  INFO(off << " of " << ref.size() << " vertices differ");
  CHECK(double(off) <= 0.005 * double(ref.size()));
  CHECK(peak > 0);
}

TEST_CASE("render kernels: integrate.cl's material functions match MaterialEval", "[render][kernel]") {
  Model ours = test::heterogeneous_model(12, 3, 0.25, 5);
  Model edited = ours;
  for (int c = 0; c < kChannels; ++c) {
    edited.edits.albedo_scale[c].assign(ours.points(), 0.8f);
    edited.edits.range_scale[c].assign(ours.points(), 1.3f);
  }
  const Model sub = test::homogeneous_model(ModelKind::SubEdit, 12, 3, 0.25, 0.6, 1.2);
  const Sample meas = test::sample_of(ours);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> off(-4.5f, 4.5f);
  std::uniform_int_distribution<int> pt(0, 143);
  std::vector<render::PairQuery> q(4000);
  for (auto& p : q) p = {pt(rng), pt(rng), off(rng), off(rng), off(rng), off(rng)};
  for (auto& p : q)
    if (pt(rng) % 4 == 0) p.dsx = std::round(p.dsx), p.dqy = std::round(p.dqy);  // integer offsets too
  for (const Model* m : std::vector<const Model*>{&ours, &edited, &sub}) {
    RenderMaterial rm;
    rm.model = m;
    CHECK(worst_pair_error(rm, q) < 1e-5);
  }
  RenderMaterial rm;
  rm.sample = &meas;
  CHECK(worst_pair_error(rm, q) < 1e-5);
}

// A sample narrower than the window: lookups land more than one period (2 (W - 1)) past its edge,
// where reflect_into still calls fmod (inside one period it skips it); an even T (the 8-wide term sum
// without a tail; the test above has T = 5).
TEST_CASE("render kernels: integrate.cl's lookups far past a narrow sample's edge match MaterialEval",
          "[render][kernel]") {
  const Model m = test::heterogeneous_model(3, 3, 0.25, 4);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> off(-3.4f, 3.4f);
  std::uniform_int_distribution<int> pt(0, 8);
  std::vector<render::PairQuery> q(2000);
  for (auto& p : q) p = {pt(rng), pt(rng), off(rng), off(rng), off(rng), off(rng)};
  RenderMaterial rm;
  rm.model = &m;
  int far = 0;
  for (const auto& p : q) far += std::fabs(float(p.ms % 3) + p.dsx) >= 4.0f;  // past one period: the fmod branch
  CHECK(far > 50);
  CHECK(worst_pair_error(rm, q) < 1e-5);
}

TEST_CASE("render kernels: integrate.cl matches the double walk for every material kind", "[render][kernel]") {
  Model ours = test::heterogeneous_model(12, 3, 0.25, 5);
  Model edited = ours;
  for (int c = 0; c < kChannels; ++c) {
    edited.edits.albedo_scale[c].assign(ours.points(), 0.8f);
    edited.edits.range_scale[c].assign(ours.points(), 1.0f);
    for (int i = 0; i < ours.points(); i += 3) edited.edits.range_scale[c][i] = 1.5f;
  }
  const Model sub = test::homogeneous_model(ModelKind::SubEdit, 12, 3, 0.25, 0.6, 1.2);
  const Sample meas = test::sample_of(ours);
  MappingOptions mo;
  mo.mode = MappingMode::Triplanar;
  mo.fit_size_mm = 6;  // support 1.06 mm (1.6 mm edited): dozens of vertices in it
  Renderer r(test::context(), procedural_mesh("sphere", 0.12), mo, MaterialGeometry::of(ours));
  const CameraFrame cam = r.camera({});
  const std::vector<Rgbf> E = r.irradiance(every_light(), cam, 1.5).irradiance;
  struct Case {
    const char* name;
    RenderMaterial m;
  };
  std::vector<Case> cases(4);
  cases[0] = {"ours", {}}, cases[1] = {"edited", {}}, cases[2] = {"subedit", {}}, cases[3] = {"measured", {}};
  cases[0].m.model = &ours, cases[1].m.model = &edited, cases[2].m.model = &sub, cases[3].m.sample = &meas;
  for (const Case& k : cases)
    for (int run = 0; run < 4; ++run) {
      const double eps = run == 0 ? 0.0 : 0.25;
      const bool average = run != 2;         // nodes with their material averages (default) or representatives
      if (!average && k.m.sample) continue;  // measured: always the representative
      const bool power = run != 3;           // the power criterion (default) or area / dist^2
      INFO(k.name << " epsilon " << eps << (average ? "" : ", representative material") << (power ? "" : ", area cut"));
      IntegratorOptions o;
      o.epsilon = eps;
      o.material_average = average;
      o.power_cut = power;
      o.method = eps == 0 ? Integrator::BruteForce : Integrator::Hierarchical;
      const Pass2Result dev = r.integrate(k.m, E, o, cam, 1.5);
      const auto ref = r.integrate_reference(k.m, E, o);
      // float vs double: 2e-4 per vertex; a node whose position sits on the window's edge may fall
      // on the other side of it in float (a jump of R^_d), so 0.5% of vertices may differ more.
      std::vector<Rgbf> reff(ref.size());
      for (std::size_t i = 0; i < ref.size(); ++i) reff[i] = {float(ref[i][0]), float(ref[i][1]), float(ref[i][2])};
      CHECK(relative_rms(dev.exitance, reff) < 2e-3);
      CHECK(fraction_off(dev.exitance, ref, 2e-4) <= 0.005);
      if (eps == 0) CHECK(worst_relative(dev.exitance, ref) < 2e-4);
      CHECK(dev.evaluations > 20 * r.report().vertices);
    }
}

TEST_CASE("render kernels: node material averages are the area means of their members", "[render][kernel]") {
  const Model ours = test::heterogeneous_model(12, 3, 0.25, 3);
  Model edited = ours;
  for (int c = 0; c < kChannels; ++c) edited.edits.range_scale[c].assign(ours.points(), 1.0f);
  for (int i = 0; i < ours.points(); i += 5)
    for (int c = 0; c < kChannels; ++c) edited.edits.range_scale[c][i] = 1.25f;
  MappingOptions mo;
  mo.fit_size_mm = 5;
  const render::Surface s = render::build_surface(procedural_mesh("torus", 0.05), mo, MaterialGeometry::of(ours));
  const render::Octree t = render::build_octree(s, 4);
  RenderMaterial m{nullptr, &ours, "ours"};
  const render::NodeMaterial nm = render::build_node_material(s, t, m);
  const int S = ours.knot_count(), T = ours.terms();
  REQUIRE(nm.values == S + T);
  for (int node : {0, 1, int(t.nodes.size()) / 2, int(t.nodes.size()) - 1}) {  // root, inner, leaf
    const auto& nd = t.nodes[std::size_t(node)];
    for (int c = 0; c < kChannels; ++c) {
      double area = 0, g2 = 0, f1 = 0;  // mean max(G[2], 0) and mean f[1]
      for (int k = nd.begin; k < nd.end; ++k) {
        const std::uint32_t v = t.order[k];
        const int mp = s.material[v];
        area += s.area[v];
        g2 += s.area[v] * std::max(0.0f, ours.iso(c, mp)[2]);
        f1 += s.area[v] * ours.factors(c).f(mp, 1);
      }
      CHECK(nm.at(node)[2 * 3 + c] == Approx(g2 / area).epsilon(1e-12));
      CHECK(nm.at(node)[(S + 1) * 3 + c] == Approx(f1 / area).epsilon(1e-12));
    }
  }
  // A single vertex's node holds exactly its own values; varying edit maps turn averaging off.
  const render::Octree single = render::build_octree(s, 1);
  const render::NodeMaterial n1 = render::build_node_material(s, single, m);
  const int leaf = int(single.nodes.size()) - 1;
  REQUIRE(single.nodes[std::size_t(leaf)].end - single.nodes[std::size_t(leaf)].begin == 1);
  const int mp = s.material[single.order[single.nodes[std::size_t(leaf)].begin]];
  CHECK(n1.at(leaf)[3 * 3 + 1] == Approx(std::max(0.0f, ours.iso(1, mp)[3])));
  CHECK(n1.at(leaf)[(S + 2) * 3 + 1] == Approx(ours.factors(1).f(mp, 2)));
  const render::NodeMaterial ne = render::build_node_material(s, t, {nullptr, &edited, "edited"});
  // Averaged: every small node of a smooth mapping, not the root (the torus's UVs wrap around it).
  CHECK_FALSE(nm.uses(0));
  std::size_t leaves = 0, leaves_used = 0, off = 0;
  for (std::size_t k = 0; k < t.nodes.size(); ++k) {
    if (t.nodes[k].leaf) ++leaves, leaves_used += nm.uses(int(k)) ? 1 : 0;
    off += nm.uses(int(k)) && !ne.uses(int(k)) ? 1 : 0;
  }
  CHECK(double(leaves_used) > 0.8 * double(leaves));
  CHECK(off > 0);                  // nodes whose members' range scales differ
  CHECK(ne.averaged_nodes() > 0);  // nodes of one edit value keep their averages
  const Sample meas = test::sample_of(ours);
  CHECK(render::build_node_material(s, t, {&meas, nullptr, "measured"}).empty());
}

TEST_CASE("render kernels: material averages bring whole nodes closer to brute force on a chessboard",
          "[render][kernel]") {
  // Squares of 3 pixels (0.75 mm) against a 2.5 mm support: nodes used whole straddle squares,
  // where one member's material point stands badly for the others.
  const Model board = test::chessboard_model(24, 5, 0.25, 4, 3);
  MappingOptions mo;
  mo.fit_size_mm = 12;
  Renderer r(test::context(), procedural_mesh("knot", 0.05), mo, MaterialGeometry::of(board));
  const CameraFrame cam = r.camera({});
  const std::vector<Rgbf> E = r.irradiance(default_lights(), cam, 1.5).irradiance;
  const RenderMaterial m{nullptr, &board, "ours"};
  IntegratorOptions brute;
  brute.method = Integrator::BruteForce;
  const auto ref = r.integrate(m, E, brute, cam, 1.5).exitance;
  for (bool power : {false, true})
    for (bool quadrature : {false, true}) {
      IntegratorOptions o;
      o.epsilon = 0.2;
      o.power_cut = power;
      o.node_quadrature = quadrature;
      o.material_average = false;
      const double rep = relative_rms(r.integrate(m, E, o, cam, 1.5).exitance, ref);
      o.material_average = true;
      const double avg = relative_rms(r.integrate(m, E, o, cam, 1.5).exitance, ref);
      INFO("power " << power << ", quadrature " << quadrature << ": representative " << rep << ", averages " << avg);
      // measured, area test: 0.77 (2.94% -> 2.26%; 2.52% -> 1.83% with quadrature); power criterion
      // (fewer whole nodes where the light is): 0.86 (1.37% -> 1.18%; 1.11% -> 0.93%)
      CHECK(avg < (power ? 0.93 : 0.85) * rep);
    }
}

// A coarse 5 mm torus mapped for model `ours`: the double walks' test surface.
static render::Surface small_torus(const Model& ours) {
  MappingOptions mo;
  mo.fit_size_mm = 5;
  return render::build_surface(procedural_mesh("torus", 0.05), mo, MaterialGeometry::of(ours));
}

TEST_CASE("render kernels: the octree walk with epsilon 0 equals the all-pairs sum", "[render][kernel]") {
  const Model ours = test::heterogeneous_model(12, 3, 0.25, 3);
  const render::Surface s = small_torus(ours);
  const RenderMaterial m{nullptr, &ours, "ours"};
  const render::MaterialEval ev(m);
  std::vector<Rgbf> E(s.size());
  for (std::size_t v = 0; v < s.size(); ++v) E[v] = {float(1 + s.pos(v).x), 1.0f, float(0.5 + 0.1 * double(v % 7))};
  for (int leaf : {1, 8}) {
    const render::Octree t = render::build_octree(s, leaf);
    const auto walk = render::reference_walk(s, t, ev, render::make_sources(s, t, E, false), 0.0, true);
    const auto all = render::reference_all_pairs(s, ev, E);
    double worst = 0;
    for (std::size_t v = 0; v < s.size(); ++v)
      for (int c = 0; c < 3; ++c) worst = std::max(worst, std::fabs(walk[v][c] - all[v][c]) / (all[v][c] + 1e-30));
    CHECK(worst < 1e-12);
  }
}

TEST_CASE("render kernels: the power criterion is area / dist^2 under even light and skips unlit nodes",
          "[render][kernel]") {
  const Model ours = test::heterogeneous_model(12, 3, 0.25, 3);
  const render::Surface s = small_torus(ours);
  const RenderMaterial m{nullptr, &ours, "ours"};
  const render::MaterialEval ev(m);
  const render::Octree t = render::build_octree(s, 8);
  // Even light: every node's power is its area times the mean irradiance, so the two cuts agree.
  const std::vector<Rgbf> even(s.size(), Rgbf{0.7f, 0.5f, 0.3f});
  const render::Sources se = render::make_sources(s, t, even, true);
  std::size_t ea = 0, ep = 0;
  const auto area = render::reference_walk(s, t, ev, se, 0.1, false, false, &ea, nullptr, false);
  const auto power = render::reference_walk(s, t, ev, se, 0.1, false, false, &ep, nullptr, true);
  CHECK(ep == ea);
  for (std::size_t v = 0; v < s.size(); ++v)
    for (int c = 0; c < 3; ++c) CHECK(power[v][c] == Approx(area[v][c]).epsilon(1e-12));
  // Light on one half only: the unlit half's nodes add nothing and are skipped; a lit node is
  // judged against the mean irradiance (half the lit one), so opened sooner than by its area.
  std::vector<Rgbf> half(s.size(), Rgbf{0, 0, 0});
  for (std::size_t v = 0; v < s.size(); ++v)
    if (s.pos(v).x > 0) half[v] = {0.7f, 0.5f, 0.3f};
  const render::Sources sh = render::make_sources(s, t, half, true);
  std::size_t ha = 0, hp = 0, hb = 0;
  const auto brute = render::reference_walk(s, t, ev, sh, 0.0, false, false, &hb, nullptr, true);
  const auto ha_m = render::reference_walk(s, t, ev, sh, 0.1, false, false, &ha, nullptr, false);
  const auto hp_m = render::reference_walk(s, t, ev, sh, 0.1, false, false, &hp, nullptr, true);
  const auto err = [&](const std::vector<render::Rgbd>& x) {
    double num = 0, den = 0;
    for (std::size_t v = 0; v < s.size(); ++v)
      for (int c = 0; c < 3; ++c)
        num += (x[v][c] - brute[v][c]) * (x[v][c] - brute[v][c]), den += brute[v][c] * brute[v][c];
    return std::sqrt(num / den);
  };
  INFO("evaluations: area cut " << ha << ", power cut " << hp << ", brute force " << hb);
  CHECK(hp < ha);  // the unlit half costs no evaluations
  CHECK(err(hp_m) < err(ha_m));
  CHECK(err(hp_m) < 0.01);
}

TEST_CASE("render kernels: the relighting cache reproduces a direct integration", "[render][kernel]") {
  const Model ours = test::heterogeneous_model(12, 3, 0.25, 4);
  MappingOptions mo;
  mo.fit_size_mm = 6;
  Renderer r(test::context(), procedural_mesh("knot", 0.03), mo, MaterialGeometry::of(ours));
  const CameraFrame cam = r.camera({});
  RenderMaterial m;
  m.model = &ours;
  IntegratorOptions fine = relight_options();
  fine.cut_epsilon = 0;  // entries exactly the walk's
  auto exact = r.relight_cache(m, fine);
  const IntegratorOptions o = relight_options();  // entries aggregated on the cut at 0.15
  auto coarse = r.relight_cache(m, o);
  CHECK(double(coarse->entries()) < 0.9 * double(exact->entries()));  // fewer entries on the cut
  // Uniform irradiance: the aggregation is exact (up to the half-float weights, 2^-11 relative).
  const std::vector<Rgbf> flat(r.surface_mesh().vertex_count(), Rgbf{1.0f, 0.5f, 0.25f});
  const auto direct_flat = r.integrate(m, flat, fine, cam, 1.5).exitance;
  CHECK(relative_rms(exact->exitance(flat), direct_flat) < 5e-4);
  CHECK(relative_rms(coarse->exitance(flat), direct_flat) < 5e-4);
  IntegratorOptions brute;
  brute.method = Integrator::BruteForce;
  for (double az : {0.0, 120.0}) {
    std::vector<Light> L(1);
    L[0].direction = {std::cos(az * 0.0174533), 0.5, std::sin(az * 0.0174533)};
    const auto E = r.irradiance(L, cam, 1.5).irradiance;
    CHECK(relative_rms(exact->exitance(E), r.integrate(m, E, fine, cam, 1.5).exitance) < 5e-4);
    // With light and shadow, irradiance varies inside a cut node: against brute force it stays
    // within the hierarchy's own error.
    const auto ref = r.integrate(m, E, brute, cam, 1.5).exitance;
    const double e_coarse = relative_rms(coarse->exitance(E), ref), e_hier = relative_rms(exact->exitance(E), ref);
    INFO("cut " << e_coarse << ", walk " << e_hier);
    CHECK(e_coarse < 0.015);
  }
}
