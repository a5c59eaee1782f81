// Shared pieces of pass 2: per-frame source strengths (area x transmitted irradiance per vertex and
// their sums per octree node, with the node positions), the sample-plane offset of a 3-D surface
// offset, and the double-precision CPU references of integrate.cl (the same octree walk, and every
// pair for the brute force).
#pragma once
#include <array>
#include <vector>

#include "lucent/render.hpp"
#include "render/material.hpp"
#include "render/node_material.hpp"
#include "render/octree.hpp"
#include "render/surface.hpp"

namespace lucent::render {

using Rgbd = std::array<double, 3>;

struct Sources {
  std::vector<Rgbd> vertex;                ///< A_j E_j per sorted vertex
  std::vector<Rgbd> node;                  ///< sum of A_j E_j over each node's vertices
  std::vector<Vec3> pos;                   ///< per node: irradiance-weighted position (or the area centroid)
  std::vector<std::array<double, 6>> cov;  ///< per node: the same weights' covariance xx yy zz xy xz yz (mm^2)
};

/// Sources of one frame. Node sums come from prefix sums in double over the sorted vertices.
/// Irradiance-weighted positions weight by the luminance of A E; a node without light keeps its
/// area centroid (as do all nodes when irradiance_weighted is false).
Sources make_sources(const Surface& s, const Octree& t, const std::vector<Rgbf>& irradiance, bool irradiance_weighted);

/// A 3-D offset in a point's sample plane, in pixels: the direction of its projection onto the
/// frame (t, b), the length of the 3-D distance; along the normal it points to sample +x.
void plane_offset(Vec3 t, Vec3 b, Vec3 delta, double inv_pitch, double* dx, double* dy);

/// R^_d from a source at `pos` with vertex `rep`'s material point and frame, to vertex `o`.
Rgbd pair_weight(const Surface& s, const MaterialEval& m, std::uint32_t rep, Vec3 pos, std::uint32_t o);

/// R^_d from octree node `node` at `pos` to vertex o: with the node's material averages where
/// `nm` has them for it (node_material.hpp), else with its representative's material point.
Rgbd node_pair_weight(const Surface& s, const MaterialEval& m, const NodeMaterial* nm, int node, std::uint32_t rep,
                      Vec3 pos, std::uint32_t o);

/// A node used whole, seen from vertex o: one evaluation at its position, or (quadrature) the
/// 3-point rule along the direction to o over the node's spread: 2/3 R(c') + 1/6 (R(c' + h u) +
/// R(c' - h u)), h = sqrt(3 u.C.u), c' = c - u tr(C_perp) / (2 r) (the lateral spread lengthens
/// the mean distance), exact to second order in the node's size. *evals counts the evaluations.
/// Its material: as node_pair_weight (nm null: the representative's).
Rgbd node_weight(const Surface& s, const MaterialEval& m, const NodeMaterial* nm, int node, std::uint32_t rep, Vec3 pos,
                 const std::array<double, 6>& cov, std::uint32_t o, bool quadrature, std::size_t* evals);

/// Support radius (mm) of a material on this surface.
double support_mm(const Surface& s, const MaterialEval& m);

/// The power criterion's floor: a node is judged as if its mean irradiance were at least this
/// share of the mesh's (integrate.cl POWER_FLOOR), so a dim region is still integrated at 1/floor
/// times epsilon rather than not at all.
constexpr double kPowerFloor = 1.0 / 4;

/// Luminance of an RGB value (the power criterion's weights).
inline double luminance(const Rgbd& v) {
  return 0.2126 * v[0] + 0.7152 * v[1] + 0.0722 * v[2];
}

/// The octree walk of integrate.cl in double: exitance per vertex (vertex order of the surface);
/// *evaluations gets the number of R^_d evaluations. epsilon = 0 is every pair in support. Nodes
/// used whole take their material averages from nm (null: their representatives'). power_cut:
/// a node is used whole when max(power, area e floor) / dist^2 < epsilon e (power: the luminance
/// of its area-weighted irradiance; e: the mesh's mean irradiance), and one without light is
/// skipped (IntegratorOptions::power_cut).
std::vector<Rgbd> reference_walk(const Surface& s, const Octree& t, const MaterialEval& m, const Sources& src,
                                 double epsilon, bool quadrature, bool window_edges = false,
                                 std::size_t* evaluations = nullptr, const NodeMaterial* nm = nullptr,
                                 bool power_cut = false);

/// Every vertex pair within the support, without the octree (the walk's own reference).
std::vector<Rgbd> reference_all_pairs(const Surface& s, const MaterialEval& m, const std::vector<Rgbf>& irradiance);

/// One pair for eval_pairs (integrate.cl): material points and offsets (pixels) on both sides.
struct PairQuery {
  int ms = 0, mo = 0;
  float dsx = 0, dsy = 0, dqx = 0, dqy = 0;
};
/// R^_d of each pair evaluated by the kernel's material functions (the test of MaterialEval::pair).
std::vector<Rgbf> device_pairs(const Context& ctx, const RenderMaterial& m, const std::vector<PairQuery>& q);

}  // namespace lucent::render
