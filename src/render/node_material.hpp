// Per-node material averages of pass 2: what a node used whole stands for, instead of one member's
// (the representative's) material point. Area-weighted over the node's vertices, so they do not
// depend on the light (the relighting cache stays valid), built once per octree and model.
#pragma once
#include <algorithm>
#include <cstdint>
#include <vector>

#include "lucent/render.hpp"
#include "render/material.hpp"
#include "render/octree.hpp"
#include "render/surface.hpp"

namespace lucent::render {

/// For a node used whole, R^_d = sqrt(P_s P_q) (eq. 3) summed over its members j. Where the mapping
/// is continuous and isometric over the node, member j (material point m_j, offset d_j to the
/// query) exits at m_j + d_j, the same point for every j, so the source side G_{m_j}(r)
/// (f_{m_j} . h_exit) has a common h_exit and its member mean is linear in the members' G and f:
/// mean(G_j(r) f_j) . h_exit, which the node approximates by mean G_j(r) (mean f_j . h_exit) (the
/// representative's own G and f are a one-member sample of it; the exact S x T table of mean
/// G[k] f[t] was measured too: 4.6x the memory for no less error on the dragon). The query side
/// G_{m_o}(r) (f_{m_o} . h_{m_o + d_q}) belongs to the query; its lookups spread by the node's size
/// around the one at the node's position, so it stays as it is. Per node and channel:
///   ours, T > 0:  mean max(G_j[k], 0) (S), then mean f_j[t] (T)
///   ours, T = 0:  mean max(G_j[k], 0)  (S)
///   SubEdit:      sqrt(mean P_j[k])  (S; the kernel interpolates sqrt P, so the knots hold P's mean)
///   measured:     nothing (the tables are too big to average: the representative stays)
/// A node whose members' edit maps (albedo or range scale) differ is not averaged (flag 0): a range
/// scale changes where each member's profile is read, which no mean table captures. Neither is a
/// node whose members' material points do not follow its representative's frame (a UV seam, a
/// mirrored tile's edge, a stretched chart: mapping_defect): their exits do not meet, and f_j . h
/// at another member's exit is an NMF product outside f_j's window, which the fit never saw.
/// Default mapping defect (pixels) up to which a node is averaged: material points are whole
/// pixels, so a perfect mapping already shows up to ~0.7.
constexpr double kMaxMappingDefect = 1.5;

struct NodeMaterial {
  MaterialKind kind = MaterialKind::Measured;
  int S = 0, T = 0;
  int values = 0;              ///< per node and channel (0: no averages)
  std::vector<double> mean;    ///< [node][value][channel]
  std::vector<char> averaged;  ///< per node: 1 where its members share the edit maps

  bool empty() const { return values == 0; }
  const double* at(int node) const { return mean.data() + std::size_t(node) * std::size_t(values) * 3; }
  bool uses(int node) const { return values > 0 && averaged[std::size_t(node)] != 0; }
  std::size_t averaged_nodes() const {
    return values > 0 ? std::size_t(std::count(averaged.begin(), averaged.end(), char(1))) : 0;
  }
  /// Device layout: per node 1 + values float4, the first (flag, 0, 0, 0), then (R, G, B, 0) each.
  std::vector<float> packed() const;
  std::size_t device_bytes() const { return std::size_t(averaged.size()) * (1 + std::size_t(values)) * 16; }
};

/// The averages over every node of `t` (sorted vertex ranges) for material `m`. A node is
/// averaged only where its members' material points follow the representative's frame within
/// max_defect_px pixels (a continuous, isometric mapping over the node): only then do the members'
/// exits meet, and f_j . h_exit (an NMF product, meaningful inside the window only) stays valid.
NodeMaterial build_node_material(const Surface& s, const Octree& t, const RenderMaterial& m,
                                 double max_defect_px = kMaxMappingDefect);

/// A fingerprint of the model data the averages depend on (kind, sizes, knots, profiles, factors,
/// edit maps): the renderer keeps the averages while it stays the same.
std::uint64_t material_fingerprint(const RenderMaterial& m);

}  // namespace lucent::render
