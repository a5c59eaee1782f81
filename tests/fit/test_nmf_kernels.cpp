// kernels/nmf.cl against its double CPU references (src/fit/nmf_reference.cpp), and the NMF
// invariants: the objective never increases (both losses), a rank-1 target is recovered exactly.
#include <algorithm>
#include <catch2/catch.hpp>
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

// A random symmetric profile in (0, 2) (P(i, k) == P(i + d_k, mirror k), as symmetric_profiles()
// guarantees) and random knots in (0.1, 1) with ~10% zeros, so Omega has holes inside the window.
void random_nmf_data(const NmfLayout& lay, int S, std::vector<float>& P, std::vector<float>& iso, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<float> up(0.0f, 2.0f), ug(0.1f, 1.0f), u01(0.0f, 1.0f);
  P.assign(lay.entry_floats(), fit::kNoEntry);
  const Window win = lay.window();
  fit::for_each_valid_entry(lay, [&](int x, int y, int k, std::size_t e) {
    const std::size_t mirror = lay.entry(x + win.dx(k), y + win.dy(k), win.mirror(k));
    if (mirror >= e) P[e] = P[mirror] = up(gen);
  });
  iso.resize(std::size_t(lay.points()) * S);
  for (float& v : iso) v = u01(gen) < 0.1f ? 0.0f : ug(gen);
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

std::vector<float> to_float(const std::vector<double>& v) {
  return std::vector<float>(v.begin(), v.end());
}

}  // namespace

// One layout per kernel variant a device can get (nmf_tuning()): every vector width in both loop
// shapes (one pass per offset, and the CPUs' row passes), and the GPU shape (one point per
// work-item, entry blocks of 32, 32 x 4 work-groups). The row passes run every width with 2 point
// rows per work-item (the CPU default), widths 1 and 16 with 1 row and width 4 with 3 rows; Hh = 11
// leaves a partial block of rows for 2 and 3. Term blocks: 1 at T = 1; at T = 5 sums in blocks of
// 2 (two blocks and a remainder), and the FH pass in blocks of 2 where rows > 1 (else all 5 terms).
struct Variant {
  int vw, block, lx, ly;
  bool row_pass = false, newton = false;
  int rows = 1;
};
const Variant kVariants[] = {{1, 0, 1, 8},
                             {2, 0, 1, 8},
                             {4, 0, 1, 8},
                             {8, 0, 1, 8},
                             {16, 0, 1, 8},
                             {1, 32, 32, 4},
                             {1, 0, 1, 8, true, false, 1},
                             {16, 0, 1, 8, true, true, 1},
                             {1, 0, 1, 8, true, true, 2},
                             {2, 0, 1, 8, true, false, 2},
                             {4, 0, 1, 8, true, true, 2},
                             {8, 0, 1, 8, true, false, 2},
                             {16, 0, 1, 8, true, false, 2},
                             {4, 0, 1, 8, true, false, 3}};

TEST_CASE("fit: nmf kernels agree with the double references", "[fit][nmf][kernel]") {
  // 13 x 11 points and R = 3: windows reach every edge, and every width leaves lanes past W.
  // (Each width and T is its own kernel build, seconds on a fresh CI machine: two T per width.)
  const RadialKnots knots = RadialKnots::for_window(5, 3);
  for (const Variant& v : kVariants) {
    // 1: a single row; 5: odd, the FMA chain split in two (FH blocks of 2: first block, one pass
    // of the block loop, remainder). The CPU default shape also gets T = 6: whole FH blocks after
    // the first, the block loop running twice (as T = 16 with blocks of 8 does).
    std::vector<int> terms = {1, 5};
    if (v.vw == 16 && v.row_pass && !v.newton && v.rows == 2) terms.push_back(6);
    for (int T : terms)
      for (NmfLoss loss : {NmfLoss::GKL, NmfLoss::Residual}) {
        fit::NmfTuning tune{v.vw, v.block, v.lx, v.ly};
        tune.row_pass = v.row_pass;
        tune.newton_recip = v.newton;
        tune.term_block = T == 1 ? 1 : 2;
        tune.rows_per_item = v.rows;
        tune.fh_block = v.rows > 1 && T > 1 ? 2 : 0;
        const NmfLayout lay = fit::nmf_layout(13, 11, 3, T, tune);
        std::vector<float> P, iso, F, H;
        random_nmf_data(lay, knots.size(), P, iso, 7u + unsigned(T));
        const fit::NmfData data{&P, &iso, knots, loss, 0.05};
        fit::initial_factors(lay, 42, 0, F, H);
        fit::NmfSolver solver(test::context(), lay, knots.size(), fit::kNmfFloor, &tune);
        solver.set_data(data);
        solver.set_factors(F, H);
        INFO("VW = " << v.vw << ", block " << lay.EB << ", row pass " << v.row_pass << " (rows " << v.rows << ", TB "
                     << tune.term_block << ", TA " << tune.fh_block << ", Newton " << v.newton << "), T = " << T
                     << ", loss " << to_string(loss));

        // Objective and FH: float32 sums of ~1000 positive terms, tolerance 1e-5 relative.
        std::vector<double> fh_ref;
        const double d_ref = fit::reference_objective(lay, data, F, H, &fh_ref);
        std::vector<float> fh;
        const double d_dev = solver.reconstruct(fh);
        CHECK(d_dev == Approx(d_ref).epsilon(1e-5));
        double worst = 0;
        for (std::size_t n = 0; n < fh.size(); ++n)
          worst = std::max(worst, std::fabs(fh[n] - fh_ref[n]) / std::max(fh_ref[n], 1e-30));
        CHECK(worst < 1e-5);

        // One iteration: H then F (with the new H). Ratios of float32 sums: tolerance 1e-4 relative.
        const std::vector<double> H1 = fit::reference_update_h(lay, data, F, H);
        double d_mid = 0;
        const std::vector<double> F1 = fit::reference_update_f(lay, data, F, to_float(H1), &d_mid);
        const double d_iter = solver.iterate();
        std::vector<float> Fd, Hd;
        solver.get_factors(Fd, Hd);
        CHECK(max_rel_diff(lay, Hd, H1) < 1e-4);
        CHECK(max_rel_diff(lay, Fd, F1) < 1e-4);
        CHECK(d_iter == Approx(d_mid).epsilon(1e-5));
        // The zero border stays zero, also past W where the last work-item's lanes end.
        CHECK(Hd[lay.factor(0, -1, 0)] == 0.0f);
        CHECK(Fd[lay.factor(T - 1, lay.W, lay.H - 1)] == 0.0f);
        CHECK(Fd[lay.factor(0, lay.W + 1, lay.H)] == 0.0f);

        // An over-relaxed iteration from the device's state: X (num / den)^omega, the step through
        // exp2 / log2 (step_pow) against std::pow in double; the ratio's 1e-4 grows by omega.
        // Without the objective, this is also what runs the row pass's constant-flag copy of the
        // coefficient loop (kernels/nmf.cl, coef_row) for both updates.
        const double omega = 1.8;
        solver.set_overrelaxation(omega);
        const std::vector<double> H2 = fit::reference_update_h(lay, data, Fd, Hd, omega);
        const std::vector<double> F2 = fit::reference_update_f(lay, data, Fd, to_float(H2), nullptr, omega);
        solver.iterate(false);
        std::vector<float> Fo, Ho;
        solver.get_factors(Fo, Ho);
        CHECK(max_rel_diff(lay, Ho, H2) < 2e-4);
        CHECK(max_rel_diff(lay, Fo, F2) < 2e-4);
      }
  }
}

TEST_CASE("fit: nmf objective never increases, both losses", "[fit][nmf]") {
  const Sample s = test::blocked_sample(14, 10, 3, 6);
  const NmfLayout lay(s.width(), s.height(), s.radius(), 4);
  const RadialKnots knots = RadialKnots::for_window(8, s.radius());
  for (NmfLoss loss : {NmfLoss::GKL, NmfLoss::Residual}) {
    const std::vector<float> P = fit::symmetric_profiles(s, 1, lay);
    std::vector<float> iso = fit::fit_isotropic(lay, P, knots);
    fit::clean_knots(iso, knots.size());
    fit::NmfSolver solver(test::context(), lay, knots.size());
    solver.set_data(fit::NmfData{&P, &iso, knots, loss, 0.01});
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
  // P = G(r) f_i f_j: symmetric, with the isotropic term known, so Q = P / G = f f^T is rank 1.
  const NmfLayout lay(16, 9, 2, 1);
  const RadialKnots knots = RadialKnots::for_window(4, 2);
  const std::vector<float> g = {2.0f, 1.0f, 0.6f, 0.2f};
  auto f = [](int x, int y) {
    return 0.5 + 0.05 * x + 0.3 * std::cos(0.9 * x) * std::sin(0.5 * y + 0.2) + 0.1 * (y % 3);
  };
  std::vector<float> P(lay.entry_floats(), fit::kNoEntry), iso;
  for (int i = 0; i < lay.points(); ++i) iso.insert(iso.end(), g.begin(), g.end());
  const Window win = lay.window();
  fit::for_each_valid_entry(lay, [&](int x, int y, int k, std::size_t e) {
    const double G = knots.eval(g.data(), std::hypot(double(win.dx(k)), double(win.dy(k))));
    P[e] = static_cast<float>(G * f(x, y) * f(x + win.dx(k), y + win.dy(k)));
  });
  for (NmfLoss loss : {NmfLoss::GKL, NmfLoss::Residual}) {
    const fit::NmfData data{&P, &iso, knots, loss, 0.0};
    fit::NmfSolver solver(test::context(), lay, knots.size());
    solver.set_data(data);
    std::vector<float> F, H;
    fit::initial_factors(lay, 9, 0, F, H);
    solver.set_factors(F, H);
    for (int it = 0; it < 300; ++it) {
      solver.iterate();
      solver.normalize();
    }
    std::vector<float> fh;
    solver.reconstruct(fh);
    double worst = 0;
    fit::for_each_valid_entry(lay, [&](int x, int y, int k, std::size_t e) {
      const double q = f(x, y) * f(x + win.dx(k), y + win.dy(k));
      worst = std::max(worst, std::fabs(fh[e] - q) / q);
    });
    INFO("loss " << to_string(loss));
    CHECK(worst < 1e-3);
  }
}
