// Helpers for the editing tests: small synthetic models built in the test (smooth positive F and
// H around 1, an exponential isotropic term with spatially varying albedo), and the reference
// albedo / range of a point computed from Model::profile() in double precision.
#pragma once
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>

#include "lucent/model.hpp"

namespace lucent::test {

/// W x H model with window R, T terms: G_x(r) = a_x exp(-r / l_c) (knots of for_window), F and H
/// smooth random fields with f . h ~ 1, so that A_x is about 0.3 - 0.6 per channel.
inline Model synthetic_model(int W, int H, int R, int T, std::uint64_t seed = 1, double pitch = 0.25,
                             ModelKind kind = ModelKind::Ours) {
  Model m(kind, W, H, R, pitch, RadialKnots::for_window(8, std::max(R, 1)), T);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  const double px = U(rng) * 6, py = U(rng) * 6;
  for (int c = 0; c < kChannels; ++c) {
    const double l = 1.0 + 0.5 * c;  // decay length in pixels
    for (int i = 0; i < m.points(); ++i) {
      const int x = i % W, y = i / W;
      const double a = 0.45 * (1 + 0.3 * std::sin(0.3 * x + px) * std::cos(0.25 * y + py));
      // Discrete normalisation: sum_d exp(-|d|/l) ~ 2 pi l^2 (+ the centre pixel), in 1/mm^2.
      const double norm = a / ((2 * M_PI * l * l + 0.5) * pitch * pitch);
      for (int s = 0; s < m.knot_count(); ++s)
        m.iso(c, i)[s] = static_cast<float>(norm * std::exp(-m.knots().radius(s) / l));
    }
    if (kind != ModelKind::Ours || T == 0) continue;
    Factors& f = m.factors(c);
    for (int t = 0; t < T; ++t) {
      const double fx = 0.1 + 0.4 * U(rng), fy = 0.1 + 0.4 * U(rng), ph = 6 * U(rng), amp = 0.2 + 0.6 * U(rng);
      const double gx = 0.1 + 0.4 * U(rng), gy = 0.1 + 0.4 * U(rng), gh = 6 * U(rng);
      for (int i = 0; i < m.points(); ++i) {
        const int x = i % W, y = i / W;
        f.f(i, t) = static_cast<float>(1 + amp * std::sin(fx * x + fy * y + ph));
        f.h(t, i) = static_cast<float>((1 + amp * std::cos(gx * x - gy * y + gh)) / T);
      }
    }
  }
  return m;
}

/// p^2 sum over the valid window of P^_x(d) and p sum |d| P / sum P (Model::profile, double).
inline void reference_maps(const Model& m, int c, int i, double& albedo, double& range_mm) {
  const int x = i % m.width(), y = i / m.width(), R = m.radius();
  double s = 0, f = 0;
  for (int dy = -R; dy <= R; ++dy)
    for (int dx = -R; dx <= R; ++dx) {
      if (x + dx < 0 || y + dy < 0 || x + dx >= m.width() || y + dy >= m.height()) continue;
      const double p = m.profile(c, i, dx, dy);
      s += p;
      f += std::hypot(double(dx), double(dy)) * p;
    }
  albedo = m.pitch_mm() * m.pitch_mm() * s;
  range_mm = s > 0 ? m.pitch_mm() * f / s : 0;
}

/// True when every stored value of point i (iso, F row, H column, edit maps) is bitwise equal in
/// both models (same T).
inline bool same_point(const Model& a, const Model& b, int i) {
  auto eq = [](float u, float v) { return std::memcmp(&u, &v, sizeof u) == 0; };
  if (a.terms() != b.terms()) return false;
  for (int c = 0; c < kChannels; ++c) {
    for (int s = 0; s < a.knot_count(); ++s)
      if (!eq(a.iso(c, i)[s], b.iso(c, i)[s])) return false;
    for (int t = 0; t < a.terms(); ++t)
      if (!eq(a.factors(c).f(i, t), b.factors(c).f(i, t)) || !eq(a.factors(c).h(t, i), b.factors(c).h(t, i)))
        return false;
    if (!eq(a.edits.albedo(c, i), b.edits.albedo(c, i)) || !eq(a.edits.range(c, i), b.edits.range(c, i))) return false;
  }
  return true;
}

/// Every stored value of two models bitwise equal.
inline bool same_model(const Model& a, const Model& b) {
  if (a.width() != b.width() || a.height() != b.height() || a.terms() != b.terms()) return false;
  for (int i = 0; i < a.points(); ++i)
    if (!same_point(a, b, i)) return false;
  return true;
}

}  // namespace lucent::test
