// Deterministic building blocks of the procedural materials: a seeded uniform generator that is
// identical on every platform (std:: distributions are not), value noise and fBm (Perlin 1985
// style lattice noise with smoothstep interpolation), and a palette of media with voxel ids.
#pragma once
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "acquire/rng.hpp"
#include "lucent/acquire.hpp"
#include "lucent/error.hpp"

namespace lucent::mc {

/// Uniform numbers from SplitMix64, the same bits everywhere.
class PatternRng {
 public:
  explicit PatternRng(std::uint64_t seed) : s_(splitmix64(seed ^ 0x5EEDC0FFEEULL)) {}
  double uniform() { return static_cast<double>(splitmix64(s_++) >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  std::uint64_t s_;
};

/// Lattice value noise in [0, 1) at (x, y, z) in lattice units.
inline double value_noise(double x, double y, double z, std::uint64_t seed) {
  const double fx = std::floor(x), fy = std::floor(y), fz = std::floor(z);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy), iz = static_cast<std::int64_t>(fz);
  auto lattice = [&](std::int64_t a, std::int64_t b, std::int64_t c) {
    std::uint64_t h = splitmix64(seed ^ static_cast<std::uint64_t>(a) * 0x9E3779B97F4A7C15ULL);
    h = splitmix64(h ^ static_cast<std::uint64_t>(b) * 0xC2B2AE3D27D4EB4FULL);
    h = splitmix64(h ^ static_cast<std::uint64_t>(c) * 0x165667B19E3779F9ULL);
    return static_cast<double>(h >> 11) * 0x1.0p-53;
  };
  auto smooth = [](double t) { return t * t * (3 - 2 * t); };
  const double u = smooth(x - fx), v = smooth(y - fy), w = smooth(z - fz);
  auto lerp = [](double a, double b, double t) { return a + (b - a) * t; };
  const double x00 = lerp(lattice(ix, iy, iz), lattice(ix + 1, iy, iz), u);
  const double x10 = lerp(lattice(ix, iy + 1, iz), lattice(ix + 1, iy + 1, iz), u);
  const double x01 = lerp(lattice(ix, iy, iz + 1), lattice(ix + 1, iy, iz + 1), u);
  const double x11 = lerp(lattice(ix, iy + 1, iz + 1), lattice(ix + 1, iy + 1, iz + 1), u);
  return lerp(lerp(x00, x10, v), lerp(x01, x11, v), w);
}

/// Fractal sum of `octaves` noise octaves (lacunarity 2, gain 1/2), normalized to [0, 1);
/// `scale_mm` is the size of the coarsest features.
inline double fbm(double x, double y, double z, double scale_mm, int octaves, std::uint64_t seed) {
  double sum = 0, amp = 1, norm = 0, f = 1 / scale_mm;
  for (int o = 0; o < octaves; ++o) {
    sum += amp * value_noise(x * f, y * f, z * f, seed + static_cast<std::uint64_t>(o));
    norm += amp;
    amp *= 0.5;
    f *= 2;
  }
  return sum / norm;
}

/// The media of a volume under construction; ids are indices into it.
class Palette {
 public:
  std::uint8_t add(const Medium& m) {
    if (media_.size() >= 256) throw Error("acquire: a material needs more than 256 media");
    media_.push_back(m);
    return static_cast<std::uint8_t>(media_.size() - 1);
  }
  /// Medium at t in [0, 1] between a and b, quantized to `levels` ids (added on first use).
  std::vector<std::uint8_t> ramp(const Medium& a, const Medium& b, int levels) {
    std::vector<std::uint8_t> ids;
    for (int l = 0; l < levels; ++l) {
      const double t = levels == 1 ? 0.0 : static_cast<double>(l) / (levels - 1);
      Medium m{a.name + "~" + b.name + "." + std::to_string(l), {}, {}, a.g + (b.g - a.g) * t};
      for (int c = 0; c < 3; ++c) {
        m.sigma_s[c] = a.sigma_s[c] + (b.sigma_s[c] - a.sigma_s[c]) * t;
        m.sigma_a[c] = a.sigma_a[c] + (b.sigma_a[c] - a.sigma_a[c]) * t;
      }
      ids.push_back(add(m));
    }
    return ids;
  }
  std::vector<Medium> take() { return std::move(media_); }

 private:
  std::vector<Medium> media_;
};

}  // namespace lucent::mc
