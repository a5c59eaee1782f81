// Where the windowed NMF keeps its data (one channel): window entries point-major [i][k] with the
// window padded to a multiple of 8 offsets, F and H point-major [p][t] on a zero-padded grid with
// T padded to the term vector width. The only place with this index arithmetic; kernels/nmf.cl
// mirrors it through its GEOMETRY_ARGS.
#pragma once
#include <algorithm>
#include <cstddef>
#include <vector>

#include "lucent/sample.hpp"

namespace lucent::fit {

struct NmfLayout {
  int W = 0, H = 0, R = 0;  ///< sample size and window radius
  int T = 0;                ///< NMF terms
  int TV = 8;               ///< term vector width of the kernels: 4 for T <= 4, else 8
  int TP = 0;               ///< T rounded up to TV (padded terms stay 0)
  int PY = 2;               ///< points per work-item of nmf_update (register blocking along y)
  int K8 = 0;               ///< window size (2R+1)^2 rounded up to 8 (entries processed 8 at a time)
  int guard = 0;            ///< floats before the first and after the last entry row
  int top = 0;              ///< zero rows of the factor grid above the sample (R + 8)
  int Wp = 0, Hp = 0;       ///< padded factor grid: W + 2R columns, top + H + top + PY rows

  NmfLayout() = default;
  NmfLayout(int width, int height, int radius, int terms, int points_per_item = 2)
      : W(width), H(height), R(radius), T(terms), PY(points_per_item) {
    TV = T <= 4 ? 4 : 8;
    TP = (T + TV - 1) / TV * TV;
    K8 = (window().size() + 7) / 8 * 8;
    const int side = 2 * R + 1;
    guard = ((PY - 1) * side + 8 + 7) / 8 * 8;
    // A chunk of 8 entries may start up to 7 entries before a window's first row and end up to 7
    // after its last (PY - 1 rows below for the blocked points): 8 extra rows cover both for any R.
    top = R + 8;
    Wp = W + 2 * R;
    Hp = top + H + top + PY;
  }

  Window window() const { return Window{R}; }
  int K() const { return window().size(); }
  int points() const { return W * H; }

  /// Floats of an entry array (P or G): points x K8 and the two guards.
  std::size_t entry_floats() const { return std::size_t(points()) * K8 + 2 * std::size_t(guard); }
  /// Index of entry (x, y, k) in an entry array.
  std::size_t entry(int x, int y, int k) const { return guard + (std::size_t(y) * W + x) * K8 + k; }

  /// Floats of F or H on the padded grid: Wp x Hp points x TP terms.
  std::size_t factor_floats() const { return std::size_t(Wp) * Hp * TP; }
  /// Index of term t of point (x, y) in a padded factor array; x in [-R, W + R), y in [-top, H + top).
  std::size_t factor(int t, int x, int y) const { return (std::size_t(y + top) * Wp + (x + R)) * TP + t; }
  /// Offset on the factor grid of the exit of window entry k, dy * Wp + dx with dy = k / side - R,
  /// dx = k % side - R, for every k a kernel chunk can reach (past K too).
  std::vector<int> grid_offsets() const {
    const int side = 2 * R + 1;
    std::vector<int> o(std::size_t(K8) + std::size_t(PY) * side + 8);
    for (std::size_t k = 0; k < o.size(); ++k) o[k] = (int(k) / side - R) * Wp + (int(k) % side - R);
    return o;
  }
};

/// Calls fn(x, y, k, e) for every window entry whose exit lies in the sample, point by point
/// (k innermost, so the entry arrays stream); e = lay.entry(x, y, k).
template <class Fn>
void for_each_valid_entry(const NmfLayout& lay, Fn&& fn) {
  const int R = lay.R, side = 2 * R + 1;
  for (int y = 0; y < lay.H; ++y)
    for (int x = 0; x < lay.W; ++x) {
      const std::size_t base = lay.entry(x, y, 0);
      for (int dy = std::max(-R, -y); dy <= std::min(R, lay.H - 1 - y); ++dy)
        for (int dx = std::max(-R, -x); dx <= std::min(R, lay.W - 1 - x); ++dx) {
          const int k = (dy + R) * side + dx + R;
          fn(x, y, k, base + k);
        }
    }
}

}  // namespace lucent::fit
