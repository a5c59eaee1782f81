// Counter-keyed random streams for Monte Carlo kernels, LANES photons wide: SplitMix64
// (Steele, Lea & Flood 2014) hashes (seed, point, channel, photon) into the 128-bit state of a
// xoshiro128** generator (Blackman & Vigna 2018), whose 32-bit operations vectorize on CPUs.
// A photon's stream depends only on its key. src/acquire/rng.hpp is the bit-identical C++ twin.
#ifndef LUCENT_RNG_H
#define LUCENT_RNG_H

#ifndef LANES
#error "rng.h needs LANES (2, 4, 8 or 16)"
#endif
// Everything is inlined into the kernel loop, so per-lane state stays in registers.
#ifndef INLINE
#define INLINE static inline __attribute__((always_inline))
#endif
#define RNG_CAT_(a, b) a##b
#define RNG_CAT(a, b) RNG_CAT_(a, b)
typedef RNG_CAT(uint, LANES) uintv;

typedef struct {
  uintv s0, s1, s2, s3;
} rngv_t;

INLINE ulong splitmix64(ulong x) {
  ulong z = x + 0x9E3779B97F4A7C15UL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9UL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBUL;
  return z ^ (z >> 31);
}

// Key of the (seed, point, channel) part, shared by all photons of one entry point and channel.
INLINE ulong rng_point_key(ulong seed, ulong point, uint channel) {
  return splitmix64(splitmix64(seed) ^ ((point << 2) | channel));
}

// State s[0..3] of the stream of `photon` under a point key (scalar: once per photon). Never all
// zero: the second half is splitmix64 of the first, and splitmix64(0) != 0.
INLINE void rng_seed(ulong point_key, ulong photon, uint* s) {
  const ulong a = splitmix64(splitmix64(point_key ^ photon)), b = splitmix64(a);
  s[0] = (uint)a;
  s[1] = (uint)(a >> 32);
  s[2] = (uint)b;
  s[3] = (uint)(b >> 32);
}

// Where `take` is set, lanes switch to the streams in `fresh`.
INLINE void rng_select(rngv_t* r, const rngv_t* fresh, RNG_CAT(int, LANES) take) {
  r->s0 = select(r->s0, fresh->s0, take);
  r->s1 = select(r->s1, fresh->s1, take);
  r->s2 = select(r->s2, fresh->s2, take);
  r->s3 = select(r->s3, fresh->s3, take);
}

INLINE uintv rng_next(rngv_t* r) {
  const uintv result = rotate(r->s1 * 5u, (uintv)7u) * 9u;
  const uintv t = r->s1 << 9;
  r->s2 ^= r->s0;
  r->s3 ^= r->s1;
  r->s1 ^= r->s2;
  r->s0 ^= r->s3;
  r->s2 ^= t;
  r->s3 = rotate(r->s3, (uintv)11u);
  return result;
}

// Uniform in [0, 1) with 24 random bits (every value exact in float).
INLINE RNG_CAT(float, LANES) rng_uniform(rngv_t* r) {
  return RNG_CAT(convert_float, LANES)(rng_next(r) >> 8) * 0x1.0p-24f;
}

#endif
