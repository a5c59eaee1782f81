// Per-node material averages of pass 2: what a node used whole stands for, instead of one member's
// (the representative's) material point. Area-weighted over the node's vertices, so they do not
// depend on the light (the relighting cache stays valid), built once per octree and model.
#pragma once
#include <cstdint>
#include <vector>

#include "lucent/render.hpp"
#include "render/material.hpp"
#include "render/octree.hpp"
#include "render/surface.hpp"

namespace lucent::render {

/// For a node used whole, R^_d = sqrt(P_s P_q) (eq. 3) summed over its members j. On a locally
/// planar mapping member j (material point m_j, offset d_j to the query) exits near the query's
/// material point for every j, so the source side is G_{m_j}(r) (f_{m_j} . h_exit) with a common
/// h_exit: its member mean is (sum over the hat weights of r) mean(G_{m_j}[k] f_{m_j}[t]) . h_exit,
/// exact for that mapping. The query side G_{m_o}(r) (f_{m_o} . h_{m_o - d_j}) reads h near m_j:
/// its mean uses mean(h_{m_j}). Per node and channel:
///   ours, T > 0:  M[k][t] = mean max(G_j[k], 0) f_j[t]  (S x T), then hbar[t] = mean h_{m_j}[t] (T)
///   ours, T = 0:  mean max(G_j[k], 0)  (S)
///   SubEdit:      sqrt(mean P_j[k])  (S; the kernel interpolates sqrt P, so the knots hold P's mean)
///   measured:     nothing (the tables are too big to average: the representative stays)
/// A node whose members' edit maps (albedo or range scale) differ is not averaged (flag 0): a range
/// scale changes where each member's profile is read, which no mean table captures.
struct NodeMaterial {
  MaterialKind kind = MaterialKind::Measured;
  int S = 0, T = 0;
  int values = 0;              ///< per node and channel (0: no averages)
  std::vector<double> mean;    ///< [node][value][channel]
  std::vector<char> averaged;  ///< per node: 1 where its members share the edit maps

  bool empty() const { return values == 0; }
  const double* at(int node) const { return mean.data() + std::size_t(node) * std::size_t(values) * 3; }
  bool uses(int node) const { return values > 0 && averaged[std::size_t(node)] != 0; }
  /// Device layout: per node 1 + values float4, the first (flag, 0, 0, 0), then (R, G, B, 0) each.
  std::vector<float> packed() const;
  std::size_t device_bytes() const { return std::size_t(averaged.size()) * (1 + std::size_t(values)) * 16; }
};

/// The averages over every node of `t` (sorted vertex ranges) for material `m`.
NodeMaterial build_node_material(const Surface& s, const Octree& t, const RenderMaterial& m);

/// A fingerprint of the model data the averages depend on (kind, sizes, knots, profiles, factors,
/// edit maps): the renderer keeps the averages while it stays the same.
std::uint64_t material_fingerprint(const RenderMaterial& m);

}  // namespace lucent::render
