// The material side of pass 2: R^_d between two surface points from their material points and
// their sample-plane offsets, for the three representations the renderer compares (paper Fig. 1):
//   ours     R^ = sqrt(P^_xi(d_i) P^_xo(d_o)),  P^_x(d) = a_x / s_x^2 G_x(|d| / s_x) (f_x . h_{x + d / s_x})
//   SubEdit  R^ = sqrt(P_xi(r) P_xo(r))  (edit maps as above, no F H)
//   measured R  = (R_d(x_i, x_i + d_i) + R_d(x_o, x_o + d_o)) / 2, the symmetrised data (DESIGN §1.2)
// with d_i, d_o the offsets to the other point in each point's own sample plane (eq. 3; on a
// plane d_o = -d_i). Past the sample's edge the data end: the models read H at the position
// reflected back into the sample; the measured data are read at the offset mirrored at the edge.
// MaterialEval is the double-precision CPU reference; MaterialTables is what integrate.cl reads.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "lucent/render.hpp"

namespace lucent::render {

enum class MaterialKind { Ours = 0, SubEdit = 1, Measured = 2 };

// The window covers its pixels' area, |d_x|, |d_y| <= R + 1/2 pixels: an edge pixel's value holds
// to its outer border (the data are per pixel), and beyond the last knot (R sqrt 2) the radial
// profile keeps its last value. Model::profile, defined at integer offsets, agrees there.

class MaterialEval {
 public:
  explicit MaterialEval(const RenderMaterial& m);
  MaterialKind kind() const { return kind_; }
  /// R^_d (1/mm^2, per channel) between material points mi, mo with offsets (pixels) di, do_.
  std::array<double, 3> pair(int mi, double dix, double diy, int mo, double dox, double doy) const;
  /// P^_x(d) of channel c at material point m (ours / SubEdit only), continuous offset d in pixels.
  double profile(int c, int m, double dx, double dy) const;
  /// Tabulated R_d(x_m, x_m + d) of channel c (measured only), bilinear in d.
  double measured(int c, int m, double dx, double dy) const;
  /// Largest |d| (pixels) with a non-zero R^_d: (R + 1/2) sqrt(2) times the largest range scale.
  double support_pixels() const { return support_px_; }
  /// Whether a node of radius rho (pixels) at offset d from material point m covers part of the
  /// window's edge (|d_x| or |d_y| = R x range scale), where R^_d jumps to 0 (integrate.cl).
  bool straddles_edge(int m, double dx, double dy, double rho) const;
  /// R^_d of an octree node used whole (ours / SubEdit; node_material.hpp): the source side from
  /// the node's area-mean tables `mean` ([value][channel]) read at the representative's material
  /// point ms and edit maps, the query side the query's own profile at mo.
  std::array<double, 3> pair_node(const double* mean, int ms, double dsx, double dsy, int mo, double dqx,
                                  double dqy) const;

 private:
  double reflect(double q, int n) const;
  /// sum over the four texels j around the exit m + (ex, ey), reflected into the sample, of the
  /// bilinear weight times at(j): h bilinear at the exit (eq. 3).
  template <class At>
  double at_exit(int m, double ex, double ey, At at) const;
  double node_source(int c, const double* mean, int m, double dx, double dy) const;
  const Model* model_ = nullptr;
  const Sample* sample_ = nullptr;
  MaterialKind kind_ = MaterialKind::Ours;
  int W_ = 0, H_ = 0, R_ = 0;
  double support_px_ = 0;
};

/// Device tables of one material and the -D defines of its integrate.cl build.
/// Per-channel values are float4 (R, G, B, 0), so the kernel evaluates all channels at once.
struct MaterialTables {
  MaterialKind kind = MaterialKind::Ours;
  std::string defines;        ///< KIND, W, H, R, S, T, EDITED
  std::vector<float> knots;   ///< S radii (pixels)
  std::vector<float> iso;     ///< [m][S] float4: knot values (SubEdit: their square roots)
  std::vector<float> F;       ///< [m][T] float4: f_m
  std::vector<float> Ht;      ///< [m][T] float4: h_m (H transposed, a bilinear tap reads T contiguous float4)
  std::vector<float> edits;   ///< [m][8]: albedo scale R G B, 1/range scale R G B, 0, 0 (EDITED only)
  std::vector<float> window;  ///< measured: [m][k] float4 R_d
  std::size_t bytes() const;
};

MaterialTables pack_material(const RenderMaterial& m);

/// Validates a material (exactly one of sample / model) and returns its geometry.
MaterialGeometry checked_geometry(const RenderMaterial& m);

}  // namespace lucent::render
