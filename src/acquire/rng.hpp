// The C++ twin of kernels/rng.h: SplitMix64-keyed xoshiro128** photon streams, bit-identical to
// one lane of the kernel's, so the CPU reference draws from the same family of streams. Keep the
// two files in step; the "acquire: rng" test checks them against each other via rng_probe.
#pragma once
#include <cstdint>

namespace lucent::mc {

inline std::uint64_t splitmix64(std::uint64_t x) {
  std::uint64_t z = x + 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/// rng_point_key() of rng.h.
inline std::uint64_t rng_point_key(std::uint64_t seed, std::uint64_t point, std::uint32_t channel) {
  return splitmix64(splitmix64(seed) ^ ((point << 2) | channel));
}

class Xoshiro128ss {
 public:
  /// The stream of one photon (rng_photon() of rng.h).
  Xoshiro128ss(std::uint64_t point_key, std::uint64_t photon) {
    const std::uint64_t a = splitmix64(splitmix64(point_key ^ photon)), b = splitmix64(a);
    s_[0] = static_cast<std::uint32_t>(a);
    s_[1] = static_cast<std::uint32_t>(a >> 32);
    s_[2] = static_cast<std::uint32_t>(b);
    s_[3] = static_cast<std::uint32_t>(b >> 32);
  }
  std::uint32_t next() {
    const std::uint32_t result = rotl(s_[1] * 5u, 7) * 9u, t = s_[1] << 9;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 11);
    return result;
  }
  /// Uniform in [0, 1) with the kernel's 24 bits.
  double uniform() { return static_cast<double>(next() >> 8) * 0x1.0p-24; }

 private:
  static std::uint32_t rotl(std::uint32_t x, int k) { return (x << k) | (x >> (32 - k)); }
  std::uint32_t s_[4];
};

}  // namespace lucent::mc
