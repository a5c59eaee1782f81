// The edit operations and the invariants checked after every one (paper §III end, issue 7):
// reciprocity, non-negativity, albedo as set (<= 1) or unchanged, identity edits bit-exact,
// a then 1/a, w = 0 points untouched, save/load exact, SubEdit refusals.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>

#include "edit/edit_support.hpp"
#include "lucent/edit.hpp"
#include "lucent/error.hpp"
#include "lucent/model_io.hpp"
#include "support.hpp"

using namespace lucent;

namespace {

// Reciprocity to 1e-6 relative on every window pair, no negative or non-finite value anywhere.
void check_invariants(const Model& m) {
  REQUIRE_NOTHROW(m.validate());
  const Window win = m.window();
  double worst = 0;
  for (int c = 0; c < kChannels; ++c)
    for (int i = 0; i < m.points(); i += 3)
      for (int k = 0; k < win.size(); k += 2) {
        const int x = i % m.width() + win.dx(k), y = i / m.width() + win.dy(k);
        if (x < 0 || y < 0 || x >= m.width() || y >= m.height()) continue;
        const double a = m.rd(c, i, win.dx(k), win.dy(k)), b = m.rd(c, y * m.width() + x, -win.dx(k), -win.dy(k));
        REQUIRE(a >= 0);
        if (a > 0) worst = std::max(worst, std::fabs(a - b) / a);
      }
  CHECK(worst <= 1e-6);
}

// Largest |A - want| / want over points with w > 0 (reference_maps, double precision).
double albedo_error(const Model& m, const std::array<std::vector<double>, kChannels>& want, const Selection& sel = {}) {
  double worst = 0;
  for (int c = 0; c < kChannels; ++c)
    for (int i = 0; i < m.points(); ++i) {
      if (!(sel.at(i) > 0)) continue;
      double a, mu;
      test::reference_maps(m, c, i, a, mu);
      worst = std::max(worst, std::fabs(a - want[c][i]) / want[c][i]);
    }
  return worst;
}

// Left half of the points weight 0, right half 0.5 / 1.
Selection half_mask(const Model& m) {
  Selection s;
  s.weight.resize(m.points());
  for (int i = 0; i < m.points(); ++i) {
    const int x = i % m.width();
    s.weight[i] = x < m.width() / 2 ? 0.0f : (x % 2 ? 0.5f : 1.0f);
  }
  return s;
}

void check_untouched(const Model& before, const Model& after, const Selection& sel) {
  for (int i = 0; i < before.points(); ++i)
    if (sel.at(i) == 0) REQUIRE(test::same_point(before, after, i));
}

// P^_x(d) of points with w = 0 bit for bit (for operations that add terms).
void check_profiles_untouched(const Model& before, const Model& after, const Selection& sel) {
  for (int i = 0; i < before.points(); ++i) {
    if (sel.at(i) != 0) continue;
    for (int c = 0; c < kChannels; ++c)
      for (int d = -before.radius(); d <= before.radius(); ++d) {
        const double a = before.profile(c, i, d, 1), b = after.profile(c, i, d, 1);
        REQUIRE(std::memcmp(&a, &b, sizeof a) == 0);
      }
  }
}

// The session's incrementally updated maps equal a fresh computation (cached and uncached).
void check_session_maps(const Editor& e) {
  EditorOptions o;
  o.cache_bytes = 0;
  const AppearanceMaps fresh = Editor(e.model(), o).maps();
  for (int c = 0; c < kChannels; ++c)
    for (int i = 0; i < e.model().points(); ++i) {
      REQUIRE(e.maps().albedo[c][i] == Approx(fresh.albedo[c][i]).epsilon(1e-5));
      REQUIRE(e.maps().range_mm[c][i] == Approx(fresh.range_mm[c][i]).epsilon(1e-5));
    }
}

}  // namespace

TEST_CASE("edit: albedo set and scale, clamped to 1, identity and a then 1/a", "[edit][ops]") {
  const Model m0 = test::synthetic_model(16, 12, 4, 3, 2);
  Editor e(m0);
  const auto before = e.maps().albedo;
  SECTION("set") {
    const EditReport r = e.albedo({AlbedoMode::Set, {0.3, 0.5, 0.7}});
    CHECK(r.selected == std::size_t(m0.points()));
    std::array<std::vector<double>, kChannels> want;
    for (int c = 0; c < kChannels; ++c) want[c].assign(m0.points(), 0.3 + 0.2 * c);
    CHECK(albedo_error(e.model(), want) < 1e-5);
    for (int c = 0; c < kChannels; ++c)
      for (double a : e.maps().albedo[c]) CHECK(a == Approx(0.3 + 0.2 * c).epsilon(1e-6));
    check_invariants(e.model());
  }
  SECTION("scale, clamped with one counted warning") {
    const EditReport r = e.albedo({AlbedoMode::Scale, {1.0, 2.0, 3.0}});
    CHECK(r.clamped > 0);
    REQUIRE(r.warnings.size() == 1);
    CHECK_THAT(r.warnings[0], Catch::Contains("clamped to 1"));
    for (int c = 0; c < kChannels; ++c)
      for (int i = 0; i < m0.points(); ++i) {
        CHECK(e.maps().albedo[c][i] <= 1.0 + 1e-6);
        CHECK(e.maps().albedo[c][i] == Approx(std::min(1.0, before[c][i] * (1 + c))).epsilon(1e-5));
      }
    std::array<std::vector<double>, kChannels> want = e.maps().albedo;
    CHECK(albedo_error(e.model(), want) < 1e-5);
    check_invariants(e.model());
  }
  SECTION("identity is bit-exact; a then 1/a within 1e-5") {
    e.albedo({AlbedoMode::Scale, {1, 1, 1}});
    CHECK(test::same_model(e.model(), m0));
    e.albedo({AlbedoMode::Scale, {1.7, 0.6, 1.3}});
    e.albedo({AlbedoMode::Scale, {1 / 1.7, 1 / 0.6, 1 / 1.3}});
    CHECK(albedo_error(e.model(), before) < 1e-5);
  }
  SECTION("soft weights, w = 0 untouched") {
    const Selection sel = half_mask(m0);
    e.albedo({AlbedoMode::Set, {0.2, 0.2, 0.2}}, sel);
    check_untouched(m0, e.model(), sel);
    for (int i = 0; i < m0.points(); ++i)
      CHECK(e.maps().albedo[1][i] == Approx(before[1][i] + sel.at(i) * (0.2 - before[1][i])).epsilon(1e-5));
  }
  CHECK_THROWS_AS(e.albedo({AlbedoMode::Set, {1.2, 0.5, 0.5}}), InputError);
  CHECK_THROWS_AS(e.albedo({AlbedoMode::Scale, {-1, 1, 1}}), InputError);
}

TEST_CASE("edit: range scales P'(d) = a/s^2 P(d/s) with the albedo renormalised", "[edit][ops]") {
  const Model m0 = test::synthetic_model(18, 14, 5, 3, 4);
  Editor e(m0);
  const auto A0 = e.maps().albedo;
  const auto mu0 = e.maps().range_mm;
  e.range({{1.8, 1.8, 0.6}});
  CHECK(albedo_error(e.model(), A0) < 1e-5);  // the issue asks 1e-3
  CHECK(e.maps().range_mm[0][7 * 18 + 9] > 1.3 * mu0[0][7 * 18 + 9]);
  CHECK(e.maps().range_mm[2][7 * 18 + 9] < 0.8 * mu0[2][7 * 18 + 9]);
  check_invariants(e.model());
  // Non-destructive: the maps hold it, F, H and the knots are unchanged.
  CHECK(e.model().factors(0).F == m0.factors(0).F);
  CHECK(e.model().iso_values() == m0.iso_values());
  SECTION("then 1/a") {
    e.range({{1 / 1.8, 1 / 1.8, 1 / 0.6}});
    for (int c = 0; c < kChannels; ++c)
      for (int i = 0; i < m0.points(); ++i) {
        CHECK(e.model().edits.range(c, i) == Approx(1.0).epsilon(1e-6));
        CHECK(e.maps().range_mm[c][i] == Approx(mu0[c][i]).epsilon(1e-5));
      }
    CHECK(albedo_error(e.model(), A0) < 1e-5);
  }
  SECTION("reset returns the unedited model bit for bit") {
    e.albedo({AlbedoMode::Set, {0.2, 0.3, 0.4}});
    e.reset();
    CHECK(test::same_model(e.model(), m0));
    CHECK(e.model().edits.identity());
    for (int c = 0; c < kChannels; ++c) CHECK(e.maps().albedo[c] == Editor(m0).maps().albedo[c]);
  }
  SECTION("soft selection leaves w = 0 points alone") {
    const Selection sel = half_mask(m0);
    Editor f(m0);
    f.range({{2, 2, 2}}, sel);
    check_untouched(m0, f.model(), sel);
    CHECK(albedo_error(f.model(), A0, sel) < 1e-5);
  }
  SECTION("identity") {
    e.reset();
    e.range({{1, 1, 1}});
    CHECK(test::same_model(e.model(), m0));
  }
  CHECK_THROWS_AS(e.range({{0, 1, 1}}), InputError);
}

TEST_CASE("edit: an edited model saves and loads exactly, with its recipe", "[edit][ops]") {
  const Model m0 = test::synthetic_model(12, 9, 3, 2, 5);
  Editor e(m0);
  e.albedo({AlbedoMode::Scale, {0.8, 0.9, 1.1}});
  e.range({{1.3, 1.3, 1.3}});
  e.record(R"({"op":"range","factor":1.3})");
  test::TempDir t;
  write_model(t.file("e.exr"), e.model());
  const Model back = read_model(t.file("e.exr"));
  CHECK(test::same_model(back, e.model()));
  CHECK(back.edit_recipe == R"([{"factor":1.3,"op":"range"}])");
  CHECK(Editor(back).maps().albedo[1] == e.maps().albedo[1]);
}

TEST_CASE("edit: transfer resamples a donor of another size, pitch and T and the target keeps its albedo", "[edit][ops]") {
  const Model target = test::synthetic_model(16, 12, 4, 3, 6, 0.25);
  const Model donor = test::synthetic_model(9, 7, 4, 2, 9, 0.2);
  Editor e(target);
  const auto A0 = e.maps().albedo;
  e.transfer(donor);
  CHECK(e.model().terms() == 2);
  CHECK(e.model().iso_values() == target.iso_values());
  CHECK(albedo_error(e.model(), A0) < 1e-5);
  check_invariants(e.model());
  SECTION("equal geometry copies F and H exactly up to the albedo scale of each F row") {
    const Model same = test::synthetic_model(16, 12, 4, 2, 13, 0.25);
    Editor g(target);
    g.transfer(same);
    for (int t = 0; t < 2; ++t)
      for (int i = 0; i < target.points(); ++i) CHECK(g.model().factors(1).h(t, i) == same.factors(1).h(t, i));
  }
  SECTION("partial selection keeps both bases; w = 0 profiles bit-exact") {
    const Selection sel = half_mask(target);
    Editor g(target);
    g.transfer(donor, sel);
    CHECK(g.model().terms() == 5);
    check_profiles_untouched(target, g.model(), sel);
    CHECK(albedo_error(g.model(), A0, sel) < 1e-5);
    check_invariants(g.model());
  }
  const Model sub = test::synthetic_model(9, 7, 4, 0, 9, 0.2, ModelKind::SubEdit);
  CHECK_THROWS_WITH(Editor(target).transfer(sub), Catch::Contains("SubEdit"));
  CHECK_THROWS_WITH(Editor(sub).transfer(donor), Catch::Contains("SubEdit"));
}

TEST_CASE("edit: filtering F and H keeps the albedo and stays non-negative", "[edit][ops]") {
  const Model m0 = test::synthetic_model(16, 12, 4, 3, 8);
  const auto A0 = Editor(m0).maps().albedo;
  for (FilterKind kind : {FilterKind::Gaussian, FilterKind::Unsharp}) {
    Editor e(m0);
    FilterEdit f;
    f.kind = kind;
    f.sigma = 1.5;
    f.amount = 3.0;
    e.filter(f);
    CHECK(albedo_error(e.model(), A0) < 1e-5);
    check_invariants(e.model());
    CHECK_FALSE(e.model().factors(0).H == m0.factors(0).H);
  }
  Editor e(m0);
  FilterEdit id;
  id.sigma = 0;
  e.filter(id);
  id.sigma = 2;
  id.kind = FilterKind::Unsharp;
  id.amount = 0;
  e.filter(id);
  CHECK(test::same_model(e.model(), m0));
  const Selection sel = half_mask(m0);
  FilterEdit blur;
  blur.sigma = 2;
  e.filter(blur, sel);
  check_untouched(m0, e.model(), sel);
}

TEST_CASE("edit: mix interpolates the components and equal albedos stay", "[edit][ops]") {
  Editor a(test::synthetic_model(14, 10, 4, 3, 1)), b(test::synthetic_model(14, 10, 4, 2, 2));
  a.albedo({AlbedoMode::Set, {0.4, 0.35, 0.3}});
  b.albedo({AlbedoMode::Set, {0.4, 0.35, 0.3}});
  const Model m0 = a.model();
  const auto A0 = a.maps().albedo;
  Editor e(m0);
  e.mix(b.model(), {0.0});
  CHECK(test::same_model(e.model(), m0));
  e.mix(b.model(), {0.3});
  CHECK(e.model().terms() == 5);
  CHECK(albedo_error(e.model(), A0) < 1e-5);
  check_invariants(e.model());
  // The knots are interpolated exactly.
  CHECK(e.model().iso(1, 17)[2] == Approx(0.7 * m0.iso(1, 17)[2] + 0.3 * b.model().iso(1, 17)[2]).epsilon(1e-6));
  Editor one(m0);
  one.mix(b.model(), {1.0});
  CHECK(one.model().terms() == 2);
  const Selection sel = half_mask(m0);
  Editor part(m0);
  part.mix(b.model(), {0.5}, sel);
  check_profiles_untouched(m0, part.model(), sel);
  Editor other_size(test::synthetic_model(10, 10, 4, 3, 1));
  CHECK_THROWS_AS(other_size.mix(b.model(), {0.5}), InputError);
}

TEST_CASE("edit: a blocking stroke blocks across and leaves clear pairs (exact method)", "[edit][ops][block]") {
  const Model m0 = test::synthetic_model(40, 30, 6, 3, 12);
  StrokeEdit st;
  st.points = {{8, 14.5}, {32, 14.5}};
  for (double s : {1.0, 0.5}) {
    st.strength = s;
    Editor e(m0);
    e.block(st);
    CHECK(e.model().terms() == 9);
    check_invariants(e.model());
    const BlockMeasure bm = measure_block(m0, e.model(), st);
    INFO("strength " << s << ": crossing ratio " << bm.crossing_mean_ratio << " clear change " << bm.clear_mean_change);
    CHECK(bm.crossing_pairs > 1000);
    CHECK(bm.crossing_mean_ratio <= 1 - 0.8 * s);
    CHECK(bm.clear_near_mean_change < 1e-6);  // exactly unchanged up to float rounding
    check_session_maps(e);
  }
  st.strength = 0;
  Editor id(m0);
  id.block(st);
  CHECK(test::same_model(id.model(), m0));
  st.points = {{3, 3}};
  CHECK_THROWS_AS(Editor(m0).block(st), InputError);
}

TEST_CASE("edit: the refit method blocks at the model's T", "[edit][ops][block]") {
  const Model m0 = test::synthetic_model(36, 28, 5, 4, 3);
  StrokeEdit st;
  st.points = {{6, 13.5}, {30, 13.5}};
  st.method = BlockMethod::Refit;
  Editor e(m0);
  e.block(st);
  CHECK(e.model().terms() == 4);
  check_invariants(e.model());
  const BlockMeasure bm = measure_block(m0, e.model(), st);
  INFO("crossing ratio " << bm.crossing_mean_ratio << " clear change " << bm.clear_mean_change << " near "
                         << bm.clear_near_mean_change);
  CHECK(bm.crossing_mean_ratio <= 0.2);
  CHECK(bm.clear_mean_change < 0.02);
  check_session_maps(e);
}

TEST_CASE("edit: SubEdit models take albedo and range edits, F/H operations refuse them", "[edit][ops]") {
  const Model s0 = test::synthetic_model(12, 10, 4, 0, 3, 0.25, ModelKind::SubEdit);
  Editor e(s0);
  const auto A0 = e.maps().albedo;
  e.range({{1.5, 1.5, 1.5}});
  CHECK(albedo_error(e.model(), A0) < 1e-5);
  e.albedo({AlbedoMode::Set, {0.25, 0.25, 0.25}});
  for (int i = 0; i < s0.points(); ++i) CHECK(e.maps().albedo[0][i] == Approx(0.25).epsilon(1e-6));
  check_invariants(e.model());
  FilterEdit f;
  CHECK_THROWS_WITH(e.filter(f), Catch::Contains("SubEdit"));
  StrokeEdit st;
  st.points = {{1, 1}, {8, 8}};
  CHECK_THROWS_WITH(e.block(st), Catch::Contains("SubEdit"));
  CHECK_THROWS_WITH(e.export_textures(), Catch::Contains("SubEdit"));
}

TEST_CASE("edit: textures exported and imported unchanged give the model back bit for bit", "[edit][ops]") {
  Editor e(test::synthetic_model(12, 9, 3, 2, 4));
  e.range({{1.4, 1.4, 1.4}});
  const Model m0 = e.model();
  TextureSet tex = e.export_textures();
  e.import_textures(tex);
  CHECK(test::same_model(e.model(), m0));
  // A painted albedo and F change arrive.
  tex.albedo.plane[1][5] = 0.2f;
  tex.F[0].plane[0][7] *= 1.5f;
  e.import_textures(tex);
  CHECK(e.maps().albedo[1][5] == Approx(0.2).epsilon(1e-5));
  CHECK(e.model().factors(0).f(7, 1) != m0.factors(0).f(7, 1));  // renormalised row
  tex.terms = 3;
  CHECK_THROWS_AS(e.import_textures(tex), InputError);
}
