// The reconstruction-aware refinement (kernels/nmf_refine.cl): kernel against its double
// reference for every vector width, the MM property (J never rises), and the physics the model
// must keep: reciprocity and non-negativity of R^.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "fit/nmf_driver.hpp"
#include "fit/profile.hpp"
#include "fit/refine.hpp"
#include "fit_support.hpp"
#include "support.hpp"

using namespace lucent;
using fit::NmfLayout;

namespace {

// A refinement problem of the blocked (crack) sample: targets and weights from the sample, the
// isotropic fit, and factors after a few NMF iterations (random factors would leave R^ far from
// the data; any non-negative state is valid).
struct Problem {
  NmfLayout lay;
  RadialKnots knots;
  std::vector<float> beta, w;
  fit::RefineState state;
};

Problem make_problem(const Sample& s, int T, const fit::NmfTuning& tune, int nmf_iterations) {
  Problem p;
  p.lay = fit::nmf_layout(s.width(), s.height(), s.radius(), T, tune);
  p.knots = RadialKnots::for_window(5, s.radius());
  std::vector<float> P = fit::symmetric_profiles(s, 1, p.lay);
  p.state.iso = fit::fit_isotropic(p.lay, P, p.knots);
  fit::clean_knots(p.state.iso, p.knots.size());
  fit::NmfSolver solver(test::context(), p.lay, p.knots.size(), fit::kNmfFloor, &tune);
  solver.set_data(fit::NmfData{&P, &p.state.iso, p.knots, NmfLoss::GKL, 0.01});
  fit::initial_factors(p.lay, 5, 1, p.state.F, p.state.H);
  solver.set_factors(p.state.F, p.state.H);
  for (int it = 0; it < nmf_iterations; ++it) solver.iterate(false);
  solver.get_factors(p.state.F, p.state.H);
  p.w = fit::refine_point_weights(s);
  p.beta = fit::refine_targets(s, 1, p.lay, p.w);
  return p;
}

double max_rel(const std::vector<float>& a, const std::vector<float>& b) {
  double worst = 0, scale = 0;
  for (float v : b) scale = std::max(scale, double(std::fabs(v)));
  for (std::size_t n = 0; n < a.size(); ++n)
    worst = std::max(worst, std::fabs(double(a[n]) - b[n]) / std::max(std::fabs(double(b[n])), 1e-6 * scale));
  return worst;
}

}  // namespace

TEST_CASE("fit: refinement kernel agrees with the double reference", "[fit][refine][kernel]") {
  const Sample s = test::blocked_sample(13, 11, 3, 6);
  struct Variant {
    int vw, block, lx, ly;
  };
  for (const Variant& v :
       {Variant{1, 0, 1, 8}, Variant{4, 0, 1, 8}, Variant{8, 0, 1, 8}, Variant{16, 0, 1, 8}, Variant{1, 32, 32, 4}})
    for (int T : {1, 5}) {
      const fit::NmfTuning tune{v.vw, v.block, v.lx, v.ly};
      Problem p = make_problem(s, T, tune, 4);
      INFO("VW = " << v.vw << ", block " << p.lay.EB << ", T = " << T);
      fit::ReconRefiner r(test::context(), p.lay, p.knots, &tune);
      r.set_data(p.beta, p.w);
      r.set_state(p.state);
      // J: float32 sums of ~1000 terms of both signs around a positive total; 1e-4 relative.
      const double j_ref = fit::reference_refine_objective(p.lay, p.knots, p.beta, p.w, p.state);
      CHECK(r.objective() == Approx(j_ref).epsilon(1e-4));
      // One iteration = F, H, knots in turn, each from the state the previous one left.
      fit::RefineState ref = p.state;
      for (int which = 0; which < 3; ++which) fit::reference_refine_update(p.lay, p.knots, p.beta, p.w, ref, which);
      const double j_dev = r.iterate();
      const fit::RefineState dev = r.state();
      CHECK(max_rel(dev.F, ref.F) < 2e-4);
      CHECK(max_rel(dev.H, ref.H) < 2e-4);
      CHECK(max_rel(dev.iso, ref.iso) < 2e-4);
      CHECK(j_dev == Approx(fit::reference_refine_objective(p.lay, p.knots, p.beta, p.w, ref)).epsilon(1e-4));
      // The same iteration through run(), whose F update also returns J (kernel mode 3).
      r.set_state(p.state);
      const std::vector<double> Jrun = r.run(1, 1.0);
      const fit::RefineState dev_run = r.state();
      REQUIRE(Jrun.size() == 1);
      CHECK(Jrun[0] == Approx(j_dev).epsilon(1e-6));
      CHECK(max_rel(dev_run.F, ref.F) < 2e-4);
      CHECK(max_rel(dev_run.H, ref.H) < 2e-4);
      CHECK(max_rel(dev_run.iso, ref.iso) < 2e-4);
      // Two iterations: J after the first now comes from the second one's fused F update.
      r.set_state(p.state);
      const std::vector<double> Jrun2 = r.run(2, 1.0);
      REQUIRE(Jrun2.size() == 2);
      CHECK(Jrun2[0] == Approx(j_dev).epsilon(1e-5));
      CHECK(Jrun2[1] <= Jrun2[0] + 1e-5 * std::fabs(Jrun2[0]));
      r.set_state(dev);
      // An over-relaxed iteration, X (num / den)^omega, from the state the device holds now.
      fit::RefineState ref2 = dev;
      for (int which = 0; which < 3; ++which)
        fit::reference_refine_update(p.lay, p.knots, p.beta, p.w, ref2, which, 1.7);
      r.iterate(true, 1.7);
      const fit::RefineState dev2 = r.state();
      CHECK(max_rel(dev2.F, ref2.F) < 5e-4);
      CHECK(max_rel(dev2.H, ref2.H) < 5e-4);
      CHECK(max_rel(dev2.iso, ref2.iso) < 5e-4);
    }
}

TEST_CASE("fit: refinement never raises its objective and keeps the model reciprocal and non-negative",
          "[fit][refine]") {
  const Sample s = test::blocked_sample(16, 12, 4, 7);
  const fit::NmfTuning tune = fit::nmf_tuning(test::context());
  Problem p = make_problem(s, 3, tune, 40);
  fit::ReconRefiner r(test::context(), p.lay, p.knots, &tune);
  r.set_data(p.beta, p.w);
  r.set_state(p.state);
  double prev = r.objective();
  const double first = prev;
  for (int it = 0; it < 30; ++it) {
    const double j = r.iterate();
    INFO("iteration " << it << ": " << prev << " -> " << j);
    CHECK(j <= prev + 1e-5 * std::fabs(first));  // MM: non-increasing up to float32 sums
    prev = j;
  }
  CHECK(prev < first);  // and it does improve the NMF's result
  // The over-relaxed run from the same start: J never rises either (undone steps are redone with
  // the MM step). omega = 3 overshoots on this sample, so the undo path runs.
  r.set_state(p.state);
  const std::vector<double> Jw = r.run(30, 3.0);
  CHECK(r.rejected() > 0);
  double before = first;
  for (std::size_t it = 0; it < Jw.size(); ++it) {
    INFO("over-relaxed iteration " << it << ": " << before << " -> " << Jw[it]);
    CHECK(Jw[it] <= before + 1e-5 * std::fabs(first));
    before = Jw[it];
  }
  CHECK(Jw.back() < first);
  r.set_state(p.state);
  for (int it = 0; it < 30; ++it) r.iterate();
  const fit::RefineState st = r.state();
  for (const auto* v : {&st.iso, &st.F, &st.H})
    for (float x : *v) CHECK(x >= 0.0f);
  // The refined state as a model: R^ reciprocal (bit for bit) and non-negative.
  Model m(ModelKind::Ours, s.width(), s.height(), s.radius(), s.pitch_mm(), p.knots, p.lay.T);
  for (int c = 0; c < kChannels; ++c) {
    std::copy(st.iso.begin(), st.iso.end(), m.iso(c, 0));
    for (int t = 0; t < p.lay.T; ++t)
      for (int i = 0; i < m.points(); ++i) {
        m.factors(c).f(i, t) = st.F[p.lay.factor(t, i % s.width(), i / s.width())];
        m.factors(c).h(t, i) = st.H[p.lay.factor(t, i % s.width(), i / s.width())];
      }
  }
  const Sample rec = reconstruct(m);
  const Window win = s.window();
  for (int i = 0; i < s.points(); ++i)
    for (int k = 0; k < s.window_size(); ++k) {
      const int o = s.exit_point(i, k);
      if (o < 0) continue;
      CHECK(rec.at(1, i, k) >= 0.0f);
      CHECK(rec.at(1, i, k) == rec.at(1, o, win.mirror(k)));
    }
}

TEST_CASE("fit: refinement objective is scale-free and finite for tiny responses", "[fit][refine]") {
  // Regression: with R_d ~ 1e-24 the product a a' underflowed in float32 and J became NaN; the
  // targets are normalised by the point energies, so J must not depend on the units at all.
  const Sample s = test::blocked_sample(12, 10, 3, 5);
  Sample tiny = s;
  for (float& v : tiny.data()) v *= 1e-24f;
  const fit::NmfTuning tune = fit::nmf_tuning(test::context());
  std::vector<double> J[2];
  for (int n = 0; n < 2; ++n) {
    Problem p = make_problem(n ? tiny : s, 2, tune, 10);
    fit::ReconRefiner r(test::context(), p.lay, p.knots, &tune);
    r.set_data(p.beta, p.w);
    r.set_state(p.state);
    J[n].push_back(r.objective());
    for (int it = 0; it < 5; ++it) J[n].push_back(r.iterate());
  }
  for (std::size_t k = 0; k < J[0].size(); ++k) {
    INFO("step " << k);
    CHECK(std::isfinite(J[1][k]));
    CHECK(J[1][k] == Approx(J[0][k]).epsilon(1e-3));
  }
}

TEST_CASE("fit: the refiner and the NMF solver free their device buffers and start again", "[fit][refine]") {
  // fit_model() frees the NMF's buffers while the refinement runs and the refinement's before the
  // next channel's NMF (peak memory, docs/fitting.md): a solver or refiner set up again after that
  // must compute exactly what a fresh one computes.
  const Sample s = test::blocked_sample(14, 11, 3, 9);
  const fit::NmfTuning tune = fit::nmf_tuning(test::context());
  Problem p = make_problem(s, 3, tune, 10);

  fit::ReconRefiner r(test::context(), p.lay, p.knots, &tune);
  std::vector<double> J[2];
  fit::RefineState out[2];
  int rejected[2];
  for (int round = 0; round < 2; ++round) {
    r.set_data(p.beta, p.w);
    r.set_state(p.state);
    const int before = r.rejected();
    J[round] = r.run(12, 3.0);  // omega = 3 overshoots here: the device-side undo runs too
    rejected[round] = r.rejected() - before;
    out[round] = round == 0 ? r.state() : r.take_state();
    if (round == 0) CHECK(r.take_state().F == out[0].F);
    CHECK_THROWS_AS(r.objective(), Error);
  }
  CHECK(rejected[0] > 0);
  CHECK(rejected[1] == rejected[0]);
  CHECK(J[1] == J[0]);
  CHECK(out[1].F == out[0].F);
  CHECK(out[1].H == out[0].H);
  CHECK(out[1].iso == out[0].iso);

  std::vector<float> P = fit::symmetric_profiles(s, 1, p.lay);
  fit::NmfSolver solver(test::context(), p.lay, p.knots.size(), fit::kNmfFloor, &tune);
  std::vector<float> F[2], H[2];
  double D[2];
  for (int round = 0; round < 2; ++round) {
    solver.set_data(fit::NmfData{&P, &p.state.iso, p.knots, NmfLoss::GKL, 0.01});
    solver.set_factors(p.state.F, p.state.H);
    for (int it = 0; it < 4; ++it) solver.iterate(false);
    D[round] = solver.objective();
    solver.get_factors(F[round], H[round]);
    solver.release_buffers();
    CHECK_THROWS_AS(solver.objective(), Error);
  }
  CHECK(D[1] == D[0]);
  CHECK(F[1] == F[0]);
  CHECK(H[1] == H[0]);
}
