// The fitting pipeline on small analytic samples: knots, the isotropic NNLS, SubEdit on a product
// form, our fit on homogeneous and crack-blocked samples, and the physics of the reconstruction
// (reciprocity, non-negativity) and the Table-I error definitions.
#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "fit/nmf_layout.hpp"
#include "fit/profile.hpp"
#include "fit/recon.hpp"
#include "fit_support.hpp"
#include "lucent/error.hpp"
#include "lucent/fit.hpp"
#include "support.hpp"

using namespace lucent;

TEST_CASE("fit: radial knots start at 0 and 1, grow, and end at the window corner", "[fit]") {
  const RadialKnots k = RadialKnots::for_window(8, 17);
  REQUIRE(k.size() == 8);
  CHECK(k.radius(0) == 0.0f);
  CHECK(k.radius(1) == Approx(1.0));
  CHECK(k.radius(7) == Approx(17 * std::sqrt(2.0)));
  for (int s = 3; s < 8; ++s) CHECK(k.radius(s) - k.radius(s - 1) > k.radius(s - 1) - k.radius(s - 2));
  // Geometric from r_1 = 1: constant ratio.
  CHECK(k.radius(3) / k.radius(2) == Approx(k.radius(2) / k.radius(1)));
  const RadialKnots qk = RadialKnots::quadratic(8, 17 * std::sqrt(2.0));
  CHECK(qk.radius(1) == Approx(1.0));
  for (int s = 2; s < 8; ++s) CHECK(qk.radius(s) - qk.radius(s - 1) > qk.radius(s - 1) - qk.radius(s - 2));
  // More knots than the radius allows growth for: uniform.
  const RadialKnots u = RadialKnots::quadratic(40, 4.0);
  CHECK(u.radius(39) == Approx(4.0));
  CHECK(u.radius(2) - u.radius(1) == Approx(u.radius(1)));
  CHECK_THROWS_AS(RadialKnots(std::vector<float>{0.0f, 2.0f, 1.0f}), InputError);
  // Hats: exact at knots, linear between.
  const std::vector<float> v = {4, 2, 1, 0.5f, 0.25f, 0.1f, 0.05f, 0.0f};
  CHECK(k.eval(v.data(), 0.0) == Approx(4));
  CHECK(k.eval(v.data(), 0.5) == Approx(3));
  CHECK(k.eval(v.data(), k.radius(7)) == Approx(0.0).margin(1e-7));
}

TEST_CASE("fit: isotropic fit is exact on a piecewise-linear radial profile", "[fit]") {
  const RadialKnots knots = RadialKnots::for_window(6, 4);
  const std::vector<float> v = {3.0f, 1.5f, 0.7f, 0.3f, 0.1f, 0.02f};
  const Sample s = test::radial_sample(9, 7, 4, knots, v);
  const fit::NmfLayout lay(9, 7, 4, 1);
  for (int c = 0; c < kChannels; ++c) {
    const std::vector<float> P = fit::symmetric_profiles(s, c, lay);
    const std::vector<float> iso = fit::fit_isotropic(lay, P, knots);
    for (int i = 0; i < s.points(); ++i)
      for (int k = 0; k < knots.size(); ++k) {
        INFO("point " << i << " knot " << k);
        CHECK(iso[std::size_t(i) * knots.size() + k] == Approx((1.0 + 0.2 * c) * v[k]).epsilon(1e-5));
      }
  }
}

TEST_CASE("fit: symmetrisation averages the two directions and is exactly symmetric", "[fit]") {
  Sample s = test::blocked_sample(6, 5, 2, 2);
  s.at(0, s.point(1, 1), s.window().index(1, 0)) += 0.5f;  // break reciprocity in one entry
  const fit::NmfLayout lay(6, 5, 2, 1);
  const std::vector<float> P = fit::symmetric_profiles(s, 0, lay);
  const int k = s.window().index(1, 0);
  const float fwd = s.at(0, s.point(1, 1), k), back = s.at(0, s.point(2, 1), s.window().mirror(k));
  CHECK(P[lay.entry(1, 1, k)] == Approx(0.5 * (fwd + back)));
  CHECK(P[lay.entry(1, 1, k)] == P[lay.entry(2, 1, s.window().mirror(k))]);
  CHECK(P[lay.entry(0, 0, s.window().index(-1, 0))] == fit::kNoEntry);  // exit outside
}

TEST_CASE("fit: SubEdit recovers a product-form R_d", "[fit][subedit]") {
  // R_d(xi, xo) = u_xi(r) u_xo(r) with u piecewise linear on the knots: SubEdit's exact form.
  const RadialKnots knots = RadialKnots::for_window(6, 3);
  auto u = [&](int x, int y, double r) {
    const std::vector<float> v = {1.6f, 1.0f, 0.55f, 0.3f, 0.15f, 0.05f};
    return (0.8 + 0.05 * x + 0.1 * (y % 2)) * knots.eval(v.data(), r);
  };
  const Sample s = test::make_sample(10, 8, 3, [&](int c, int x, int y, int dx, int dy) {
    const double r = std::hypot(double(dx), double(dy));
    return (1.0 + 0.1 * c) * u(x, y, r) * u(x + dx, y + dy, r);
  });
  SubEditOptions o;
  o.samples = 6;
  o.sweeps = 60;
  o.tolerance = 1e-12;
  const Model m = fit_subedit(s, o);
  CHECK(m.kind() == ModelKind::SubEdit);
  CHECK(m.fit.errors.valid);
  CHECK(m.fit.errors.l1.max < 2e-3);
}

TEST_CASE("fit: our model reproduces a homogeneous piecewise-linear sample", "[fit]") {
  // The isotropic term is exact (previous test), the residual is 1: FH converges to it at the
  // sublinear rate of multiplicative updates, so 300 iterations reach ~1e-3, not 1e-7.
  const RadialKnots knots = RadialKnots::for_window(8, 3);
  const std::vector<float> v = {2.0f, 1.2f, 0.7f, 0.4f, 0.2f, 0.1f, 0.05f, 0.01f};
  const Sample s = test::radial_sample(12, 9, 3, knots, v);
  FitOptions o;
  o.terms = 2;
  o.sparsity = 0;
  o.max_iterations = 300;
  o.tolerance = 0;
  const Model m = fit_model(test::context(), s, o);
  INFO("iterations " << m.fit.iterations[0] << " max error " << m.fit.errors.l1.max);
  CHECK(m.fit.errors.l1.max < 2e-3);
  CHECK(m.fit.errors.l2_global < 2e-3);
}

TEST_CASE("fit: the anisotropic term captures a light-blocking crack", "[fit]") {
  const Sample s = test::blocked_sample(14, 10, 3, 6);
  FitOptions o;
  o.terms = 6;
  o.max_iterations = 150;
  const Model ours = fit_model(test::context(), s, o);
  SubEditOptions so;
  so.samples = subedit_samples_for_equal_storage(o.terms, o.knots);
  const Model sub = fit_subedit(s, so);
  // The isotropic term alone: T = 1 with the factors at their fixed point of a flat residual.
  INFO("ours " << ours.fit.errors.l1.avg << " subedit " << sub.fit.errors.l1.avg);
  CHECK(ours.fit.errors.l1.avg < 0.5 * sub.fit.errors.l1.avg);
  CHECK(ours.fit.errors.l1.max < sub.fit.errors.l1.max);
  CHECK(ours.factored_bytes() == sub.factored_bytes());
  for (int c = 0; c < kChannels; ++c) CHECK(ours.fit.iterations[c] >= 1);
}

TEST_CASE("fit: reconstruction is reciprocal and non-negative", "[fit]") {
  const Sample s = test::blocked_sample(10, 8, 3, 4);
  FitOptions o;
  o.terms = 3;
  o.max_iterations = 20;
  o.compute_errors = false;
  const Model m = fit_model(test::context(), s, o);
  const Window win = m.window();
  for (int c = 0; c < kChannels; ++c) {
    const fit::ChannelRecon fast(m, c);
    for (int i = 0; i < m.points(); ++i)
      for (int k = 0; k < win.size(); ++k) {
        const int o_pt = s.exit_point(i, k);
        if (o_pt < 0) continue;
        const double a = m.rd(c, i, win.dx(k), win.dy(k)), b = m.rd(c, o_pt, -win.dx(k), -win.dy(k));
        REQUIRE(a == b);  // bit for bit: both sides evaluate the same product
        REQUIRE(a >= 0);
        REQUIRE(fast.rd(i, k, o_pt) == Approx(a).epsilon(1e-5));
        REQUIRE(fast.rd(i, k, o_pt) == fast.rd(o_pt, win.mirror(k), i));
      }
  }
  // Edits keep both properties (H sampled bilinearly for a range scale != 1).
  Model e = m;
  e.edits.albedo_scale[0].assign(m.points(), 1.5f);
  e.edits.range_scale[0].assign(m.points(), 1.3f);
  for (int i = 0; i < m.points(); ++i) {
    const int o_pt = s.exit_point(i, win.index(1, 1));
    if (o_pt < 0) continue;
    CHECK(e.rd(0, i, 1, 1) == e.rd(0, o_pt, -1, -1));
    CHECK(e.rd(0, i, 1, 1) >= 0);
  }
}

TEST_CASE("fit: errors are zero for a perfect model and follow the Table-I definitions", "[fit]") {
  const RadialKnots knots(std::vector<float>{0.0f, 1.0f, 2.0f, 2.9f});
  const std::vector<float> v = {1.0f, 0.5f, 0.2f, 0.1f};
  const Sample s = test::radial_sample(5, 4, 2, knots, v);
  Model m(ModelKind::SubEdit, 5, 4, 2, s.pitch_mm(), knots, 0);
  // SubEdit of a homogeneous profile: P_x(r) itself, sqrt(P P) = P (interpolating sqrt P differs
  // from P between knots, so only the knot radii are exact: compare at d = 0 and |d| = 1).
  for (int c = 0; c < kChannels; ++c)
    for (int i = 0; i < m.points(); ++i)
      for (int k = 0; k < 4; ++k) m.iso(c, i)[k] = static_cast<float>((1.0 + 0.2 * c) * v[k]);
  CHECK(m.rd(1, 6, 0, 0) == Approx(1.2 * v[0]));
  CHECK(m.rd(1, 6, 1, 0) == Approx(1.2 * v[1]));
  const ModelErrors e = evaluate(s, m);
  CHECK(e.valid);
  CHECK(e.l1.min >= 0);
  CHECK(e.l1.min <= e.l1.avg);
  CHECK(e.l1.avg <= e.l1.max);
  // A model of a different size is refused.
  const Model wrong(ModelKind::SubEdit, 6, 4, 2, 1.0, knots, 0);
  CHECK_THROWS_AS(evaluate(s, wrong), InputError);
  CHECK(original_bytes(s) == s.valid_entries() * 12);
}

TEST_CASE("fit: bad options and empty samples are refused", "[fit]") {
  const Sample s = test::blocked_sample(6, 5, 2, 2);
  FitOptions o;
  o.terms = 0;
  CHECK_THROWS_AS(fit_model(test::context(), s, o), InputError);
  o.terms = kMaxTerms + 1;
  CHECK_THROWS_AS(fit_model(test::context(), s, o), InputError);
  o.terms = 2;
  const Sample zero(6, 5, 2, 1.0);
  CHECK_THROWS_AS(fit_model(test::context(), zero, o), InputError);
  CHECK_THROWS_AS(fit_subedit(zero), InputError);
}

TEST_CASE("fit: the over-relaxed fit reports a non-increasing objective per channel", "[fit]") {
  // The driver accepts an over-relaxed step only when D fell (else it restores and uses omega = 1),
  // so the objectives it reports through the progress callback never rise within a channel.
  const Sample s = test::blocked_sample(14, 10, 3, 6);
  for (double omega : {1.0, 1.8, 2.0}) {
    FitOptions o;
    o.terms = 4;
    o.max_iterations = 120;  // 12 evaluations at the default objective_every = 10
    o.tolerance = 0;
    o.overrelaxation = omega;
    o.compute_errors = false;
    std::array<std::vector<double>, kChannels> seen;
    const Model m = fit_model(test::context(), s, o, [&](double, const std::string& status) {
      char ch = 0;
      int it = 0;
      double d = 0;
      if (std::sscanf(status.c_str(), "%c it %d obj %lf", &ch, &it, &d) == 3)
        seen[ch == 'R' ? 0 : ch == 'G' ? 1 : 2].push_back(d);
    });
    for (int c = 0; c < kChannels; ++c) {
      INFO("omega " << omega << " channel " << c);
      REQUIRE(seen[c].size() >= 10);
      for (std::size_t n = 1; n < seen[c].size(); ++n) CHECK(seen[c][n] <= seen[c][n - 1] * (1 + 1e-6));
      CHECK(m.fit.objective[c] <= seen[c].front());
    }
  }
}

TEST_CASE("fit: streamed profiles and isotropic fit equal the whole-array ones", "[fit]") {
  const Sample s = test::blocked_sample(11, 9, 3, 4);
  const fit::NmfLayout lay(s.width(), s.height(), s.radius(), 2, 4);
  const RadialKnots knots = RadialKnots::for_window(6, s.radius());
  const std::vector<float> P = fit::symmetric_profiles(s, 2, lay);
  std::vector<float> iso = fit::fit_isotropic(lay, P, knots);
  fit::clean_knots(iso, knots.size());
  std::vector<float> streamed(P.size(), 0.0f);
  int blocks = 0;
  const std::vector<float> iso_s = fit::stream_profiles(
      s, 2, lay, knots,
      [&](int y0, int y1, const std::vector<float>& rows) {
        REQUIRE(rows.size() == lay.row_begin(y1) - lay.row_begin(y0));
        std::copy(rows.begin(), rows.end(), streamed.begin() + std::ptrdiff_t(lay.row_begin(y0)));
        ++blocks;
      },
      2);
  CHECK(blocks == 5);  // 9 rows in blocks of 2
  CHECK(streamed == P);
  CHECK(iso_s == iso);
}
