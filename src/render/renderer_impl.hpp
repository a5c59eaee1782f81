// Renderer's private state: the surface, the BVH and its device copy (pass 1), the octree and
// the sorted vertex arrays on the device (pass 2), built lazily and kept between calls.
#pragma once
#include <memory>
#include <optional>
#include <string>

#include "cl/runtime.hpp"
#include "lucent/render.hpp"
#include "render/bvh.hpp"
#include "render/node_material.hpp"
#include "render/octree.hpp"
#include "render/surface.hpp"

namespace lucent {

struct Renderer::Impl {
  Context ctx;
  render::Surface surface;
  render::Bvh bvh;
  int leaf_size = -1;
  std::optional<render::Octree> octree;

  // pass 1 device data (uploaded on first use)
  bool bvh_on_device = false;
  cl::Buffer pos, nrm, bvh_lo, bvh_hi, bvh_info, tri;
  // pass 2 device data in octree order
  cl::Buffer vpos, vt, vb, vmat, node_lo, node_hi, node_info;
  std::size_t pass2_static_bytes = 0;
  // the nodes' material averages of the last model used (node_material.hpp), and their device copy
  std::optional<render::NodeMaterial> node_mat;
  std::uint64_t node_mat_key = 0;
  cl::Buffer node_mat_buf;
  double node_mat_seconds = 0;

  explicit Impl(const Context& c) : ctx(c) {}
  cl::Runtime& rt() const { return *ctx.runtime(); }
  /// Builds the octree (and its device arrays) for `leaf` when missing or built for another size.
  void ensure_octree(int leaf);
  /// The nodes' material averages for m when o asks for them (built, or kept from the last call
  /// for the same model data), else null; *built_seconds: the time building took (0 if kept).
  const render::NodeMaterial* node_material(const RenderMaterial& m, const IntegratorOptions& o, double* built_seconds);
  void ensure_bvh_on_device();
  std::size_t local_size() const;
};

}  // namespace lucent
