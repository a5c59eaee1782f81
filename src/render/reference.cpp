// Double-precision CPU references of pass 2 (integrate.cl): the same octree walk, and the
// all-pairs sum; plus the per-frame source strengths both the kernel and the references use.
#include <cmath>

#include "render/pass2.hpp"

namespace lucent::render {

Sources make_sources(const Surface& s, const Octree& t, const std::vector<Rgbf>& E, bool irradiance_weighted) {
  const std::size_t n = s.size();
  Sources src;
  src.vertex.resize(n);
  std::vector<Rgbd> prefix(n + 1, Rgbd{0, 0, 0});
  std::vector<Vec3> wpos(n + 1);
  std::vector<double> wsum(n + 1, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t v = t.order[k];
    const double a = s.area[v];
    Rgbd ae{a * E[v][0], a * E[v][1], a * E[v][2]};
    src.vertex[k] = ae;
    const double lum = 0.2126 * ae[0] + 0.7152 * ae[1] + 0.0722 * ae[2];
    for (int c = 0; c < 3; ++c) prefix[k + 1][c] = prefix[k][c] + ae[c];
    wpos[k + 1] = wpos[k] + s.pos(v) * lum;
    wsum[k + 1] = wsum[k] + lum;
  }
  src.node.resize(t.nodes.size());
  src.pos.resize(t.nodes.size());
  for (std::size_t i = 0; i < t.nodes.size(); ++i) {
    const Octree::Node& nd = t.nodes[i];
    for (int c = 0; c < 3; ++c) src.node[i][c] = prefix[nd.end][c] - prefix[nd.begin][c];
    const double w = wsum[nd.end] - wsum[nd.begin];
    src.pos[i] = nd.centroid;
    // Jensen & Buhler place a node at its irradiance-weighted position; only where light falls.
    if (irradiance_weighted && w > 1e-12 * std::max(wsum[n], 1e-300)) {
      const Vec3 p = (wpos[nd.end] - wpos[nd.begin]) * (1 / w);
      if (nd.box.dist2(p) == 0) src.pos[i] = p;  // rounding could leave the box: keep the centroid
    }
  }
  return src;
}

void plane_offset(Vec3 t, Vec3 b, Vec3 delta, double inv_pitch, double* dx, double* dy) {
  const double ld = length(delta);
  *dx = *dy = 0;
  if (ld == 0) return;
  const double px = dot(t, delta), py = dot(b, delta), lp = std::sqrt(px * px + py * py);
  if (lp <= 1e-6 * ld) {
    *dx = ld * inv_pitch;
    return;
  }
  *dx = px * (ld / lp * inv_pitch);
  *dy = py * (ld / lp * inv_pitch);
}

Rgbd pair_weight(const Surface& s, const MaterialEval& m, std::uint32_t rep, Vec3 pos, std::uint32_t o) {
  const double inv_pitch = 1 / s.geometry.pitch_mm;
  const Vec3 d = s.pos(o) - pos;  // from the source to the query
  double sx, sy, ox, oy;
  plane_offset(s.tangent[rep], s.bitangent[rep], d, inv_pitch, &sx, &sy);
  plane_offset(s.tangent[o], s.bitangent[o], -d, inv_pitch, &ox, &oy);
  return m.pair(s.material[rep], sx, sy, s.material[o], ox, oy);
}

double support_mm(const Surface& s, const MaterialEval& m) {
  return m.support_pixels() * s.geometry.pitch_mm * (1 + 1e-5) + 1e-9;
}

std::vector<Rgbd> reference_walk(const Surface& s, const Octree& t, const MaterialEval& m, const Sources& src,
                                 double eps, std::size_t* evaluations) {
  const std::size_t n = s.size();
  const double sup = support_mm(s, m), sup2 = sup * sup;
  std::vector<Rgbd> out(n, Rgbd{0, 0, 0});
  std::size_t evals = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t o = t.order[k];
    const Vec3 po = s.pos(o);
    Rgbd acc{0, 0, 0};
    auto add = [&](const Rgbd& w, const Rgbd& strength) {
      for (int c = 0; c < 3; ++c) acc[c] += w[c] * strength[c];
      ++evals;
    };
    int nd = 0;
    while (nd < int(t.nodes.size())) {
      const Octree::Node& node = t.nodes[nd];
      const double gap2 = node.box.dist2(po);
      if (gap2 > sup2) {
        nd = node.skip;
        continue;
      }
      const Vec3 dn = po - src.pos[nd];
      if (gap2 > 0 && node.area < eps * dot(dn, dn)) {
        add(pair_weight(s, m, t.order[node.rep], src.pos[nd], o), src.node[nd]);
        nd = node.skip;
        continue;
      }
      if (node.leaf) {
        for (int j = node.begin; j < node.end; ++j) {
          const Vec3 dj = po - s.pos(t.order[j]);
          if (dot(dj, dj) > sup2) continue;
          add(pair_weight(s, m, t.order[j], s.pos(t.order[j]), o), src.vertex[j]);
        }
        nd = node.skip;
        continue;
      }
      ++nd;
    }
    out[o] = acc;
  }
  if (evaluations) *evaluations = evals;
  return out;
}

std::vector<Rgbd> reference_all_pairs(const Surface& s, const MaterialEval& m, const std::vector<Rgbf>& E) {
  const std::size_t n = s.size();
  const double sup = support_mm(s, m), sup2 = sup * sup;
  std::vector<Rgbd> out(n, Rgbd{0, 0, 0});
  for (std::size_t o = 0; o < n; ++o)
    for (std::size_t j = 0; j < n; ++j) {
      const Vec3 d = s.pos(o) - s.pos(j);
      if (dot(d, d) > sup2) continue;
      const Rgbd w = pair_weight(s, m, std::uint32_t(j), s.pos(j), std::uint32_t(o));
      for (int c = 0; c < 3; ++c) out[o][c] += w[c] * s.area[j] * E[j][c];
    }
  return out;
}

}  // namespace lucent::render
