// Tests of the diffusion acquisition's solver: the device kernels against the double-precision
// direct solve, bit-for-bit reproducibility, energy balance, convergence, and bad options.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <vector>

#include "acquire/diffusion.hpp"
#include "acquire/diffusion_reference.hpp"
#include "lucent/acquire.hpp"
#include "lucent/error.hpp"
#include "support.hpp"

using namespace lucent;
using diff::PointResult;

namespace {

AcquireOptions small(const std::string& material, int w, int h, int R) {
  AcquireOptions o;
  o.method = AcquireMethod::Diffusion;
  o.material = material;
  o.width = w;
  o.height = h;
  o.radius = R;
  o.margin = 4;
  return o;
}

// Sum |a - b| over the window relative to sum b (the Table-I measure of DESIGN §1.3).
double l1(const std::vector<double>& a, const std::vector<double>& b) {
  double num = 0, den = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    num += std::fabs(a[k] - b[k]);
    den += b[k];
  }
  return den > 0 ? num / den : 0;
}

}  // namespace

TEST_CASE("diffusion: kernels match the double-precision direct solve", "[acquire][diffusion]") {
  // Heterogeneous slabs (stone: grains, cracks; chessboard: blocking borders) and both source
  // models; device MG-CG in float to a relative residual of 1e-7 against Eigen's sparse Cholesky
  // in double on the same operator. Tolerance: window L1 1e-4 and exit fractions 1e-5 (float
  // rounding over ~20k cells; the solver tolerance alone allows ~1e-6).
  const diff::Tuning t = diff::tuning_for(test::context().device());
  struct Case {
    const char* material;
    DiffusionSource source;
    int c;
  };
  for (const Case& k : {Case{"stone", DiffusionSource::Line, 0}, Case{"stone", DiffusionSource::Point, 2},
                        Case{"chessboard", DiffusionSource::Line, 1}}) {
    AcquireOptions o = small(k.material, 11, 9, 3);
    o.source = k.source;
    o.tolerance = 1e-7;
    const std::vector<std::array<int, 2>> pts = {{0, 0}, {5, 4}, {10, 8}};
    const auto dev = diff::solve_points(test::context(), o, pts, k.c);
    const auto ref = diff::reference_points(o, pts, k.c, t);
    REQUIRE(dev.size() == pts.size());
    for (std::size_t p = 0; p < pts.size(); ++p) {
      INFO(k.material << (k.source == DiffusionSource::Line ? " line" : " point") << " channel " << k.c << " point ("
                      << pts[p][0] << ", " << pts[p][1] << ")");
      const diff::Exits &a = dev[p].exits, &b = ref[p].exits;
      CHECK(dev[p].converged);
      CHECK(l1(a.window, b.window) < 1e-4);
      CHECK(a.in_window == Approx(b.in_window).margin(1e-5));
      CHECK(a.out_window == Approx(b.out_window).margin(1e-5));
      CHECK(a.transmission == Approx(b.transmission).margin(1e-5));
      CHECK(a.absorption == Approx(b.absorption).margin(1e-5));
      CHECK(a.lateral == Approx(b.lateral).epsilon(1e-4).margin(1e-5));
    }
  }
}
