// Per-node material averages (node_material.hpp): area-weighted sums bottom-up over the octree
// (a node's children follow it in depth-first order), then divided by the node's area.
#include "render/node_material.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "render/pass2.hpp"

namespace lucent::render {

namespace {

// The member terms of vertex material point m into out[value * 3 + c] (node_material.hpp).
void member_terms(const Model& md, MaterialKind kind, int m, double* out) {
  const int S = md.knot_count(), T = kind == MaterialKind::Ours ? md.terms() : 0;
  for (int c = 0; c < kChannels; ++c) {
    const float* g = md.iso(c, m);
    if (kind == MaterialKind::SubEdit) {
      for (int k = 0; k < S; ++k) out[k * 3 + c] = std::max(0.0, double(g[k]));  // P at the knots
    } else if (T == 0) {
      for (int k = 0; k < S; ++k) out[k * 3 + c] = std::max(0.0, double(g[k]));
    } else {
      const Factors& f = md.factors(c);
      for (int k = 0; k < S; ++k) out[k * 3 + c] = std::max(0.0, double(g[k]));
      for (int t = 0; t < T; ++t) out[(S + t) * 3 + c] = f.f(m, t);
    }
  }
}

// Largest distance (pixels) between a member's material point and where the representative's
// frame puts it: (m_j - m_rep) against plane_offset(p_j - p_rep). Small where the mapping is
// continuous and isometric over the node; large across a UV seam, a mirrored tile's edge or a
// stretched chart, where members' exits m_j + d_j no longer meet.
double mapping_defect(const Surface& s, const Octree& t, const Octree::Node& nd) {
  const int W = s.geometry.width;
  const std::uint32_t r = t.order[std::size_t(nd.rep)];
  const double inv_pitch = 1 / s.geometry.pitch_mm;
  const int mr = s.material[r];
  double worst = 0;
  for (int k = nd.begin; k < nd.end; ++k) {
    const std::uint32_t v = t.order[std::size_t(k)];
    double ox, oy;
    plane_offset(s.tangent[r], s.bitangent[r], s.pos(v) - s.pos(r), inv_pitch, &ox, &oy);
    const double ex = double(s.material[v] % W - mr % W) - ox, ey = double(s.material[v] / W - mr / W) - oy;
    worst = std::max(worst, std::sqrt(ex * ex + ey * ey));
  }
  return worst;
}

bool same_edits(const Model& md, int a, int b) {
  for (int c = 0; c < kChannels; ++c)
    if (md.edits.albedo(c, a) != md.edits.albedo(c, b) || md.edits.range(c, a) != md.edits.range(c, b)) return false;
  return true;
}

}  // namespace

std::vector<float> NodeMaterial::packed() const {
  const std::size_t n = averaged.size(), block = 1 + std::size_t(values);
  std::vector<float> p(std::max<std::size_t>(1, n * block) * 4, 0.0f);
  for (std::size_t i = 0; i < n; ++i) {
    float* b = p.data() + i * block * 4;
    b[0] = averaged[i] ? 1.0f : 0.0f;
    const double* v = at(int(i));
    for (int k = 0; k < values; ++k)
      for (int c = 0; c < 3; ++c) b[(1 + k) * 4 + c] = float(v[k * 3 + c]);
  }
  return p;
}

NodeMaterial build_node_material(const Surface& s, const Octree& t, const RenderMaterial& mat, double max_defect_px) {
  NodeMaterial nm;
  nm.averaged.assign(t.nodes.size(), 0);
  if (!mat.model) return nm;  // measured: the representative stays
  const Model& md = *mat.model;
  nm.kind = md.kind() == ModelKind::SubEdit ? MaterialKind::SubEdit : MaterialKind::Ours;
  nm.S = md.knot_count();
  nm.T = nm.kind == MaterialKind::Ours ? md.terms() : 0;
  nm.values = nm.T > 0 ? nm.S + nm.T : nm.S;
  const std::size_t V = std::size_t(nm.values) * 3, N = t.nodes.size();
  nm.mean.assign(N * V, 0.0);
  std::vector<double> area(N, 0.0), terms(V);
  const bool edited = !md.edits.identity();
  for (std::size_t i = N; i-- > 0;) {  // children (higher indices) before their parent
    const Octree::Node& nd = t.nodes[i];
    double* sum = nm.mean.data() + i * V;
    const int first = s.material[t.order[nd.begin]];
    bool uniform = true;
    if (nd.leaf) {
      for (int k = nd.begin; k < nd.end; ++k) {
        const std::uint32_t v = t.order[k];
        member_terms(md, nm.kind, s.material[v], terms.data());
        for (std::size_t q = 0; q < V; ++q) sum[q] += s.area[v] * terms[q];
        area[i] += s.area[v];
        if (edited) uniform = uniform && same_edits(md, first, s.material[v]);
      }
    } else {
      for (int c = int(i) + 1; c < nd.skip; c = t.nodes[std::size_t(c)].skip) {
        const double* cs = nm.mean.data() + std::size_t(c) * V;
        for (std::size_t q = 0; q < V; ++q) sum[q] += cs[q];
        area[i] += area[std::size_t(c)];
        uniform = uniform && nm.averaged[std::size_t(c)] &&
                  (!edited || same_edits(md, first, s.material[t.order[t.nodes[std::size_t(c)].begin]]));
      }
    }
    nm.averaged[i] = uniform ? 1 : 0;
  }
  for (std::size_t i = 0; i < N; ++i)  // members whose exits do not meet: the representative
    if (nm.averaged[i] && mapping_defect(s, t, t.nodes[i]) > max_defect_px) nm.averaged[i] = 0;
  for (std::size_t i = 0; i < N; ++i) {
    double* m = nm.mean.data() + i * V;
    if (area[i] > 0) {
      for (std::size_t q = 0; q < V; ++q) m[q] /= area[i];
    } else {  // no area (degenerate): the representative's own values
      member_terms(md, nm.kind, s.material[t.order[t.nodes[i].rep]], m);
    }
    if (nm.kind == MaterialKind::SubEdit)  // the kernel interpolates sqrt P between the knots
      for (std::size_t q = 0; q < V; ++q) m[q] = std::sqrt(m[q]);
  }
  return nm;
}

std::uint64_t material_fingerprint(const RenderMaterial& mat) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a over the bytes
  auto add = [&h](const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t k = 0; k < n; ++k) h = (h ^ b[k]) * 1099511628211ull;
  };
  auto vec = [&add](const std::vector<float>& v) {
    const std::size_t n = v.size();
    add(&n, sizeof n);
    if (n) add(v.data(), n * sizeof(float));
  };
  if (!mat.model) {
    const void* p = mat.sample;
    add(&p, sizeof p);
    return h;
  }
  const Model& md = *mat.model;
  const int head[6] = {int(md.kind()), md.width(), md.height(), md.radius(), md.knot_count(), md.terms()};
  add(head, sizeof head);
  vec(md.knots().radii());
  vec(md.iso_values());
  for (int c = 0; c < kChannels; ++c) {
    vec(md.factors(c).F), vec(md.factors(c).H);
    vec(md.edits.albedo_scale[c]), vec(md.edits.range_scale[c]);
  }
  return h;
}

}  // namespace lucent::render
