// kernels/nmf.cl against its double CPU references (src/fit/nmf_reference.cpp), and the NMF
// invariants: the objective never increases (both losses), a rank-1 target is recovered exactly.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "fit/nmf_solver.hpp"
#include "fit/profile.hpp"
#include "fit_support.hpp"
#include "support.hpp"

using namespace lucent;
using lucent::fit::NmfLayout;

namespace {

// Random q in (0.1, 2) and w in (0.1, 1) on valid entries, with ~5% of them masked (w = 0).
void random_nmf_data(const NmfLayout& lay, std::vector<float>& q, std::vector<float>& w, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<float> uq(0.1f, 2.0f), uw(0.1f, 1.0f), u01(0.0f, 1.0f);
  q.assign(lay.entry_floats(), 0.0f);
  w.assign(lay.entry_floats(), 0.0f);
  const Window win = lay.window();
  for (int k = 0; k < win.size(); ++k)
    for (int y = 0; y < lay.H; ++y)
      for (int x = 0; x < lay.W; ++x) {
        const int xo = x + win.dx(k), yo = y + win.dy(k);
        if (xo < 0 || yo < 0 || xo >= lay.W || yo >= lay.H) continue;
        q[lay.entry(x, y, k)] = uq(gen);
        if (u01(gen) > 0.05f) w[lay.entry(x, y, k)] = uw(gen);
      }
}

double max_rel_diff(const NmfLayout& lay, const std::vector<float>& dev, const std::vector<double>& ref) {
  double worst = 0;
  for (int t = 0; t < lay.T; ++t)
    for (int y = 0; y < lay.H; ++y)
      for (int x = 0; x < lay.W; ++x) {
        const std::size_t n = lay.factor(t, x, y);
        worst = std::max(worst, std::fabs(dev[n] - ref[n]) / std::max(std::fabs(ref[n]), 1e-30));
      }
  return worst;
}

std::vector<float> to_float(const std::vector<double>& v) { return std::vector<float>(v.begin(), v.end()); }

}  // namespace

TEST_CASE("fit: nmf kernels agree with the double references", "[fit][nmf][kernel]") {
  // 13 x 11 points: the last vector block of a row is partial, and R = 3 reaches every edge.
  for (int T : {1, 3, 8}) {
    const NmfLayout lay(13, 11, 3, T);
    std::vector<float> q, w, F, H;
    random_nmf_data(lay, q, w, 7u + unsigned(T));
    fit::initial_factors(lay, 42, 0, F, H);
    fit::NmfSolver solver(test::context(), lay);
    solver.set_data(q.data(), w.data());
    solver.set_factors(F, H);

    // Objective and FH: float32 sums of ~1000 positive terms, tolerance 1e-5 relative.
    std::vector<double> fh_ref;
    const double d_ref = fit::reference_objective(lay, q, w, F, H, &fh_ref);
    std::vector<float> fh;
    const double d_dev = solver.reconstruct(fh);
    CHECK(d_dev == Approx(d_ref).epsilon(1e-5));
    double worst = 0;
    for (std::size_t n = 0; n < fh.size(); ++n)
      worst = std::max(worst, std::fabs(fh[n] - fh_ref[n]) / std::max(fh_ref[n], 1e-30));
    CHECK(worst < 1e-5);

    // One iteration: H then F (with the new H). Ratios of float32 sums: tolerance 1e-4 relative.
    const std::vector<double> H1 = fit::reference_update_h(lay, q, w, F, H);
    double d_mid = 0;
    const std::vector<double> F1 = fit::reference_update_f(lay, q, w, F, to_float(H1), &d_mid);
    const double d_iter = solver.iterate();
    std::vector<float> Fd, Hd;
    solver.get_factors(Fd, Hd);
    INFO("T = " << T);
    CHECK(max_rel_diff(lay, Hd, H1) < 1e-4);
    CHECK(max_rel_diff(lay, Fd, F1) < 1e-4);
    CHECK(d_iter == Approx(d_mid).epsilon(1e-5));
    // The padding stays zero (the F pass relies on H = 0 outside the sample only for speed).
    CHECK(Hd[lay.factor(0, -1, 0)] == 0.0f);
    CHECK(Fd[lay.factor(0, lay.W + 1, lay.H)] == 0.0f);
  }
}

TEST_CASE("fit: nmf objective never increases, both losses", "[fit][nmf]") {
  const Sample s = test::blocked_sample(14, 10, 3, 6);
  const NmfLayout lay(s.width(), s.height(), s.radius(), 4);
  const RadialKnots knots = RadialKnots::for_window(8, s.radius());
  for (NmfLoss loss : {NmfLoss::GKL, NmfLoss::Residual}) {
    std::vector<float> P = fit::symmetric_profiles(s, 1, lay);
    const std::vector<float> iso = fit::fit_isotropic(lay, P, knots);
    const std::vector<float> w = fit::nmf_weights(lay, knots, iso, loss);
    fit::nmf_target_in_place(lay, knots, iso, 0.01, P);
    fit::NmfSolver solver(test::context(), lay);
    solver.set_data(P.data(), w.data());
    std::vector<float> F, H;
    fit::initial_factors(lay, 3, 1, F, H);
    solver.set_factors(F, H);
    double prev = solver.objective();
    const double first = prev;
    for (int it = 0; it < 60; ++it) {
      const double d = solver.iterate();
      solver.normalize();
      INFO("loss " << to_string(loss) << " iteration " << it);
      // Monotone up to float32 rounding of the objective sum.
      CHECK(d <= prev * (1 + 1e-6));
      prev = d;
    }
    CHECK(solver.objective() <= prev * (1 + 1e-6));
    CHECK(prev < 0.5 * first);
  }
}

TEST_CASE("fit: nmf recovers a rank-1 target exactly", "[fit][nmf]") {
  const NmfLayout lay(16, 9, 2, 1);
  std::vector<float> q(lay.entry_floats(), 0.0f), w(lay.entry_floats(), 0.0f);
  auto f = [](int x, int y) { return 0.5 + 0.05 * x + 0.1 * (y % 3); };
  auto h = [](int x, int y) { return 1.0 + 0.5 * std::cos(0.9 * x) * std::sin(0.5 * y + 0.2); };
  const Window win = lay.window();
  for (int k = 0; k < win.size(); ++k)
    for (int y = 0; y < lay.H; ++y)
      for (int x = 0; x < lay.W; ++x) {
        const int xo = x + win.dx(k), yo = y + win.dy(k);
        if (xo < 0 || yo < 0 || xo >= lay.W || yo >= lay.H) continue;
        q[lay.entry(x, y, k)] = static_cast<float>(f(x, y) * h(xo, yo));
        w[lay.entry(x, y, k)] = static_cast<float>(0.2 + 0.8 * std::exp(-0.3 * (win.dx(k) * win.dx(k) + win.dy(k) * win.dy(k))));
      }
  fit::NmfSolver solver(test::context(), lay);
  solver.set_data(q.data(), w.data());
  std::vector<float> F, H;
  fit::initial_factors(lay, 9, 0, F, H);
  solver.set_factors(F, H);
  for (int it = 0; it < 400; ++it) {
    solver.iterate();
    solver.normalize();
  }
  std::vector<float> fh;
  solver.reconstruct(fh);
  double worst = 0;
  for (std::size_t n = 0; n < fh.size(); ++n)
    if (w[n] > 0) worst = std::max(worst, double(std::fabs(fh[n] - q[n]) / q[n]));
  CHECK(worst < 1e-3);
}
