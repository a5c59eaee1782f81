// CPU reference transport: one photon at a time, double precision, global per-channel majorant
// (Woodcock et al. 1965), analog absorption, Henyey-Greenstein scattering, Fresnel faces.
#include "acquire/reference.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "acquire/rng.hpp"
#include "acquire/slab.hpp"

namespace lucent::mc {

namespace {

constexpr double kTwoPi = 6.283185307179586;
constexpr std::uint64_t kMaxCollisions = 1ULL << 26;  // as MAX_COLLISIONS in acquire.cl

struct Vec {
  double x, y, z;
};

// Unpolarized Fresnel reflectance leaving index eta into index 1 (Hecht eq. 4.34, 4.40).
double fresnel_exit(double cos_i, double eta) {
  if (eta == 1.0) return 0.0;
  const double sin2_t = eta * eta * std::max(0.0, 1.0 - cos_i * cos_i);
  if (sin2_t >= 1.0) return 1.0;
  const double cos_t = std::sqrt(1.0 - sin2_t);
  const double rs = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
  const double rp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
  return 0.5 * (rs * rs + rp * rp);
}

// Henyey-Greenstein cosine by CDF inversion; isotropic for |g| < 1e-3.
double sample_hg_cos(double g, double u) {
  if (std::fabs(g) < 1e-3) return 1.0 - 2.0 * u;
  const double s = (1.0 - g * g) / (1.0 - g + 2.0 * g * u);
  return std::clamp((1.0 + g * g - s * s) / (2.0 * g), -1.0, 1.0);
}

// Direction at polar cosine ct, azimuth phi about w (MCML eq. 3.24-3.25).
Vec rotate_dir(const Vec& w, double ct, double phi) {
  const double st = std::sqrt(std::max(0.0, 1.0 - ct * ct)), cp = std::cos(phi), sp = std::sin(phi);
  Vec n;
  if (std::fabs(w.z) > 0.99999) {
    n = {st * cp, st * sp, w.z > 0 ? ct : -ct};  // about +-z: cos to -z is -ct
  } else {
    const double r = std::sqrt(1.0 - w.z * w.z);
    n = {st * (w.x * w.z * cp - w.y * sp) / r + w.x * ct, st * (w.y * w.z * cp + w.x * sp) / r + w.y * ct,
         -st * cp * r + w.z * ct};
  }
  const double len = std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z);
  return {n.x / len, n.y / len, n.z / len};
}

class Tracer {
 public:
  explicit Tracer(const Slab& s) : s_(s), v_(s.volume) {
    for (int c = 0; c < kChannels; ++c)
      for (const Medium& m : v_.media) majorant_[c] = std::max(majorant_[c], m.sigma_s[c] + m.sigma_a[c]);
  }

  // Traces one photon of channel c entering at point `point` (batch row b) into `counts`.
  void trace(int point, int c, std::uint64_t photon, BatchCounts& counts, int b) {
    const AcquireOptions& o = s_.options;
    Xoshiro128ss rng(rng_point_key(o.seed, static_cast<std::uint64_t>(point), static_cast<std::uint32_t>(c)), photon);
    const int ex = point % o.width, ey = point / o.width;
    Vec p{(ex + 0.5) * o.pitch_mm, (ey + 0.5) * o.pitch_mm, 0.0}, w{0, 0, 1};
    const double maj = majorant_[c], d = v_.thickness_mm;
    std::uint64_t collisions = 0;
    for (;;) {
      const double t = maj > 0 ? -std::log(1.0 - rng.uniform()) / maj : HUGE_VAL;
      const double t_surf = w.z > 0 ? (d - p.z) / w.z : (w.z < 0 ? -p.z / w.z : HUGE_VAL);
      if (t < t_surf) {
        p = {p.x + t * w.x, p.y + t * w.y, p.z + t * w.z};
        if (++collisions > kMaxCollisions) return lost(counts, c, b);
        const Medium& m = medium_at(p);
        const double st = m.sigma_s[c] + m.sigma_a[c];
        if (rng.uniform() * maj >= st) {
          ++counts.null_collisions;
          continue;
        }
        if (rng.uniform() >= m.sigma_s[c] / st) {
          ++counts.fate_of(c, b, kAbsorbed);
          return;
        }
        const double ct = sample_hg_cos(m.g, rng.uniform());
        w = rotate_dir(w, ct, kTwoPi * rng.uniform());
        ++counts.scattering_events;
        continue;
      }
      if (t_surf == HUGE_VAL) return lost(counts, c, b);
      p = {p.x + t_surf * w.x, p.y + t_surf * w.y, w.z > 0 ? d : 0.0};
      const bool bottom = w.z > 0;
      if ((!bottom || o.bottom == Bottom::Fresnel) && rng.uniform() < fresnel_exit(std::fabs(w.z), s_.eta())) {
        w.z = -w.z;
        continue;
      }
      if (bottom) {
        ++counts.fate_of(c, b, kTransmitted);
        return;
      }
      return exit_top(p, ex, ey, counts, c, b);
    }
  }

 private:
  const Medium& medium_at(const Vec& p) const {
    auto cell = [](double q, double size, int n) {
      return static_cast<int>(std::clamp(std::floor(q / size), 0.0, static_cast<double>(n - 1)));
    };
    return v_.at(cell(p.x, v_.voxel_mm, v_.nx), cell(p.y, v_.voxel_mm, v_.ny),
                 cell(p.z, v_.thickness_mm / v_.nz, v_.nz));
  }
  void lost(BatchCounts& counts, int c, int b) { ++counts.fate_of(c, b, kLost); }
  void exit_top(const Vec& p, int ex, int ey, BatchCounts& counts, int c, int b) {
    const AcquireOptions& o = s_.options;
    const double fx = std::floor(p.x / o.pitch_mm), fy = std::floor(p.y / o.pitch_mm);
    const int R = o.radius;
    if (fx >= 0 && fy >= 0 && fx < o.width && fy < o.height) {
      const int dx = static_cast<int>(fx) - ex, dy = static_cast<int>(fy) - ey;
      if (std::abs(dx) <= R && std::abs(dy) <= R) {
        ++counts.bin(c, b, Window{R}.index(dx, dy));
        return;
      }
    }
    ++counts.fate_of(c, b, kOutOfWindow);
  }

  const Slab& s_;
  const Volume& v_;
  double majorant_[kChannels] = {0, 0, 0};
};

}  // namespace

Sample acquire_reference(const AcquireOptions& options, AcquireStats* stats) {
  const Slab slab = prepare_slab(options);
  const auto start = std::chrono::steady_clock::now();
  Tracer tracer(slab);
  SampleBuilder builder(slab);
  const int B = batch_points(slab, 1ULL << 21);
  int batches = 0;
  for (int first = 0; first < slab.points(); first += B, ++batches) {
    BatchCounts counts(first, std::min(B, slab.points() - first), slab.window().size());
    for (int c = 0; c < kChannels; ++c)
      for (int b = 0; b < counts.count; ++b)
        for (std::uint64_t ph = 0; ph < slab.options.photons; ++ph) tracer.trace(first + b, c, ph, counts, b);
    builder.add(counts);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return builder.finish("cpu-reference", seconds, batches, stats);
}

}  // namespace lucent::mc
