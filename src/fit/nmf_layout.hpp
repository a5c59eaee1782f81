// Where the windowed NMF keeps its data (one channel): window entries in planes [k][y][x] with a
// guard, F and H on a zero-padded grid. The only place with this index arithmetic; kernels/nmf.cl
// mirrors it through its GEOMETRY_ARGS.
#pragma once
#include <cstddef>

#include "lucent/sample.hpp"

namespace lucent::fit {

struct NmfLayout {
  int W = 0, H = 0, R = 0;  ///< sample size and window radius
  int T = 0;                ///< NMF terms
  int VW = 8;               ///< points per work-item (vector width)
  int Wv = 0;               ///< row stride of an entry plane: W rounded up to VW
  int guard = 0;            ///< floats before plane 0 and after the last one (>= R, multiple of VW)
  int Wp = 0, Hp = 0;       ///< padded factor grid: (Wv + 2R) x (H + 2R)

  NmfLayout() = default;
  NmfLayout(int width, int height, int radius, int terms, int vector_width = 8)
      : W(width), H(height), R(radius), T(terms), VW(vector_width) {
    Wv = (W + VW - 1) / VW * VW;
    guard = (R + VW - 1) / VW * VW + VW;
    Wp = Wv + 2 * R;
    Hp = H + 2 * R;
  }

  Window window() const { return Window{R}; }
  int K() const { return window().size(); }
  int blocks_x() const { return Wv / VW; }

  /// Floats of one entry plane (one window offset k for every point).
  std::size_t eplane() const { return std::size_t(H) * Wv; }
  /// Floats of an entry array (q or w) including both guards.
  std::size_t entry_floats() const { return std::size_t(K()) * eplane() + 2 * std::size_t(guard); }
  /// Index of entry (x, y, k) in an entry array.
  std::size_t entry(int x, int y, int k) const { return guard + std::size_t(k) * eplane() + std::size_t(y) * Wv + x; }

  /// Floats of one term of F or H on the padded grid.
  std::size_t fplane() const { return std::size_t(Wp) * Hp; }
  std::size_t factor_floats() const { return std::size_t(T) * fplane(); }
  /// Index of point (x, y), term t, in a padded factor array; x in [-R, Wv + R), y in [-R, H + R).
  std::size_t factor(int t, int x, int y) const {
    return std::size_t(t) * fplane() + std::size_t(y + R) * Wp + (x + R);
  }
};

}  // namespace lucent::fit
