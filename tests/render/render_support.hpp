// Helpers of the rendering tests: hand-written glTF files (gltf_builder.hpp), small deterministic
// materials (homogeneous and heterogeneous models and samples), and the paths of the shared meshes.
#pragma once
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gltf_builder.hpp"
#include "lucent/model.hpp"
#include "lucent/sample.hpp"

namespace lucent::test {

/// The shared assets (the Stanford bunny and dragon) live beside the project, not in it:
/// `../shared/assets` of the checkout, or `$LUCENT_SHARED_DIR/assets`. A fresh clone elsewhere
/// has none, and the test command must still pass there (README): tests that need a particular
/// asset warn and stop (LUCENT_NEED_SHARED_ASSET), tests that need some real mesh take a
/// procedural stand-in (shared_mesh_or).
inline std::string shared_asset(const std::string& name) {
  const char* env = std::getenv("LUCENT_SHARED_DIR");
  return std::string(env && *env ? env : LUCENT_SHARED_DIR) + "/assets/" + name;
}

inline bool have_shared_asset(const std::string& name) {
  std::error_code ec;
  return std::filesystem::is_regular_file(shared_asset(name), ec);
}

#define LUCENT_NEED_SHARED_ASSET(name)                                                               \
  if (!lucent::test::have_shared_asset(name)) {                                                      \
    WARN("not run: " << lucent::test::shared_asset(name) << " is not there (assets live beside the " \
                     << "project; set LUCENT_SHARED_DIR)");                                          \
    return;                                                                                          \
  }

/// A homogeneous radial profile P(r) = A / (2 pi l^2) exp(-r / l) sampled on a model's knots
/// (r in pixels, l in pixels), integrated albedo ~A.
inline Model homogeneous_model(ModelKind kind, int W, int R, double pitch, double albedo, double l_px, int T = 0) {
  Model m(kind, W, W, R, pitch, RadialKnots::for_window(8, R), T);
  const double pi = 3.141592653589793;
  for (int c = 0; c < kChannels; ++c)
    for (int i = 0; i < m.points(); ++i)
      for (int s = 0; s < m.knot_count(); ++s) {
        const double lc = l_px * (1 + 0.25 * c);  // red scatters less far than blue: colours differ
        m.iso(c, i)[s] = float(albedo / (2 * pi * lc * lc * pitch * pitch) * std::exp(-m.knots().radius(s) / lc));
      }
  for (int c = 0; c < kChannels && T > 0; ++c) {
    Factors& f = m.factors(c);
    for (int i = 0; i < m.points(); ++i)
      for (int t = 0; t < T; ++t) f.f(i, t) = t == 0 ? 1.0f : 0.0f, f.h(t, i) = t == 0 ? 1.0f : 0.0f;
  }
  return m;
}

/// A heterogeneous anisotropic model: knots vary over the sample, F and H are smooth positive
/// patterns, so the profile depends on the entry point and the direction.
inline Model heterogeneous_model(int W, int R, double pitch, int T) {
  Model m = homogeneous_model(ModelKind::Ours, W, R, pitch, 0.7, 2.0, T);
  for (int c = 0; c < kChannels; ++c) {
    for (int i = 0; i < m.points(); ++i) {
      const double x = i % W, y = i / W;
      const double g = 0.6 + 0.4 * std::sin(0.7 * x + 0.3 * c) * std::cos(0.5 * y);
      for (int s = 0; s < m.knot_count(); ++s) m.iso(c, i)[s] *= float(g);
      for (int t = 0; t < T; ++t) {
        m.factors(c).f(i, t) = float(0.5 + 0.4 * std::cos(0.9 * t + 0.2 * x - 0.3 * y + c));
        m.factors(c).h(t, i) = float(0.6 + 0.35 * std::sin(0.6 * t + 0.4 * y + 0.25 * x));
      }
    }
  }
  return m;
}

/// A chessboard of two materials (squares of `square` pixels): one scatters further and is
/// brighter, their F and H differ, so a node straddling squares mixes two distinct profiles.
inline Model chessboard_model(int W, int R, double pitch, int T, int square) {
  const Model a = homogeneous_model(ModelKind::Ours, W, R, pitch, 0.8, 2.5, T);
  const Model b = homogeneous_model(ModelKind::Ours, W, R, pitch, 0.4, 1.0, T);
  Model m = a;
  for (int i = 0; i < m.points(); ++i) {
    const bool dark = ((i % W) / square + (i / W) / square) % 2 == 1;
    for (int c = 0; c < kChannels; ++c) {
      for (int s = 0; s < m.knot_count(); ++s) m.iso(c, i)[s] = (dark ? b : a).iso(c, i)[s];
      for (int t = 0; t < T; ++t) {
        m.factors(c).f(i, t) = float(dark ? 0.3 + 0.5 * (t % 2) : 1.0 - 0.15 * t);
        m.factors(c).h(t, i) = float(dark ? 0.9 - 0.1 * t : 0.4 + 0.3 * (t % 3));
      }
    }
  }
  return m;
}

/// A sample whose R_d is the reconstruction of `m` (valid entries only): a "measured" material
/// that agrees with the model exactly.
inline Sample sample_of(const Model& m) {
  Sample s(m.width(), m.height(), m.radius(), m.pitch_mm());
  for (int c = 0; c < kChannels; ++c)
    for (int i = 0; i < s.points(); ++i)
      for (int k = 0; k < s.window_size(); ++k)
        if (s.valid(i, k)) s.at(c, i, k) = float(m.rd(c, i, s.window().dx(k), s.window().dy(k)));
  return s;
}

}  // namespace lucent::test
