// Small synthetic samples for the fit tests: analytic profiles built in the test, so every case
// runs in well under a second. `blocked` is a heterogeneous, anisotropic BSSRDF with a
// light-blocking crack; `radial` an exactly piecewise-linear isotropic one.
#pragma once
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "lucent/model.hpp"
#include "lucent/sample.hpp"

namespace lucent::test {

/// Fills R_d(c, x, y, dx, dy) = fn(c, x, y, dx, dy) on every valid entry.
inline Sample make_sample(int W, int H, int R, const std::function<double(int, int, int, int, int)>& fn,
                          double pitch = 0.5) {
  Sample s(W, H, R, pitch);
  for (int c = 0; c < kChannels; ++c)
    for (int i = 0; i < s.points(); ++i)
      for (int k = 0; k < s.window_size(); ++k)
        if (s.valid(i, k))
          s.at(c, i, k) = static_cast<float>(fn(c, s.px(i), s.py(i), s.window().dx(k), s.window().dy(k)));
  return s;
}

/// Exponential falloff, albedo varying over the sample, and a vertical crack at x = crack + 0.5
/// that passes 10% of the light: R_d is symmetric, strongly anisotropic near the crack.
inline Sample blocked_sample(int W = 12, int H = 10, int R = 3, int crack = 5) {
  return make_sample(W, H, R, [=](int c, int x, int y, int dx, int dy) {
    const double r = std::hypot(double(dx), double(dy));
    const double ax = 1.0 + 0.3 * std::sin(0.7 * x + 0.4 * y),
                 ao = 1.0 + 0.3 * std::sin(0.7 * (x + dx) + 0.4 * (y + dy));
    const bool crosses = (x <= crack) != (x + dx <= crack);
    return (0.8 + 0.1 * c) * std::sqrt(ax * ao) * std::exp(-r / (1.2 + 0.3 * c)) * (crosses ? 0.1 : 1.0);
  });
}

/// A piecewise-linear radial profile on `knots` (values v, scaled per point): exactly representable.
inline Sample radial_sample(int W, int H, int R, const RadialKnots& knots, const std::vector<float>& v) {
  return make_sample(W, H, R, [&](int c, int, int, int dx, int dy) {
    return (1.0 + 0.2 * c) * knots.eval(v.data(), std::hypot(double(dx), double(dy)));
  });
}

}  // namespace lucent::test
