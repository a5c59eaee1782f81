// Double-precision CPU references of pass 2 (integrate.cl): the same octree walk, and the
// all-pairs sum; plus the per-frame source strengths both the kernel and the references use.
#include <cmath>

#include "render/pass2.hpp"

namespace lucent::render {

Sources make_sources(const Surface& s, const Octree& t, const std::vector<Rgbf>& E, bool irradiance_weighted) {
  const std::size_t n = s.size();
  Sources src;
  src.vertex.resize(n);
  // Prefix sums over the sorted vertices of A E, and of the first and second moments of the
  // positions weighted by area and by the luminance of A E.
  struct Moments {
    double w = 0;
    Vec3 p;
    std::array<double, 6> pp{};
  };
  auto add = [](const Moments& m, double w, Vec3 p) {
    Moments r = m;
    r.w += w;
    r.p += p * w;
    const double q[6] = {p.x * p.x, p.y * p.y, p.z * p.z, p.x * p.y, p.x * p.z, p.y * p.z};
    for (int k = 0; k < 6; ++k) r.pp[k] += w * q[k];
    return r;
  };
  std::vector<Rgbd> prefix(n + 1, Rgbd{0, 0, 0});
  std::vector<Moments> by_area(n + 1), by_light(n + 1);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t v = t.order[k];
    const double a = s.area[v];
    Rgbd ae{a * E[v][0], a * E[v][1], a * E[v][2]};
    src.vertex[k] = ae;
    for (int c = 0; c < 3; ++c) prefix[k + 1][c] = prefix[k][c] + ae[c];
    by_area[k + 1] = add(by_area[k], a, s.pos(v));
    by_light[k + 1] = add(by_light[k], luminance(ae), s.pos(v));
  }
  src.node.resize(t.nodes.size());
  src.pos.resize(t.nodes.size());
  src.cov.resize(t.nodes.size());
  const double lit_floor = 1e-12 * std::max(by_light[n].w, 1e-300);
  for (std::size_t i = 0; i < t.nodes.size(); ++i) {
    const Octree::Node& nd = t.nodes[i];
    for (int c = 0; c < 3; ++c) src.node[i][c] = prefix[nd.end][c] - prefix[nd.begin][c];
    // Jensen & Buhler place a node at its irradiance-weighted position; only where light falls.
    const bool lit = irradiance_weighted && by_light[nd.end].w - by_light[nd.begin].w > lit_floor;
    const std::vector<Moments>& mm = lit ? by_light : by_area;
    const double w = mm[nd.end].w - mm[nd.begin].w;
    Vec3 c = w > 0 ? (mm[nd.end].p - mm[nd.begin].p) * (1 / w) : nd.centroid;
    if (nd.box.dist2(c) > 0) c = nd.centroid;  // rounding could leave the box
    src.pos[i] = c;
    const double cc[6] = {c.x * c.x, c.y * c.y, c.z * c.z, c.x * c.y, c.x * c.z, c.y * c.z};
    for (int k = 0; k < 6; ++k) src.cov[i][k] = w > 0 ? (mm[nd.end].pp[k] - mm[nd.begin].pp[k]) / w - cc[k] : 0.0;
    for (int k = 0; k < 3; ++k) src.cov[i][k] = std::max(0.0, src.cov[i][k]);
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

namespace {
// The offsets of a source at pos (rep's frame) and of the query o (its frame) in their sample planes.
struct PairOffsets {
  double sx, sy, ox, oy;
};
PairOffsets pair_offsets(const Surface& s, std::uint32_t rep, Vec3 pos, std::uint32_t o) {
  const double inv_pitch = 1 / s.geometry.pitch_mm;
  const Vec3 d = s.pos(o) - pos;  // from the source to the query
  PairOffsets p{};
  plane_offset(s.tangent[rep], s.bitangent[rep], d, inv_pitch, &p.sx, &p.sy);
  plane_offset(s.tangent[o], s.bitangent[o], -d, inv_pitch, &p.ox, &p.oy);
  return p;
}
}  // namespace

Rgbd pair_weight(const Surface& s, const MaterialEval& m, std::uint32_t rep, Vec3 pos, std::uint32_t o) {
  const PairOffsets p = pair_offsets(s, rep, pos, o);
  return m.pair(s.material[rep], p.sx, p.sy, s.material[o], p.ox, p.oy);
}

Rgbd node_pair_weight(const Surface& s, const MaterialEval& m, const NodeMaterial* nm, int node, std::uint32_t rep,
                      Vec3 pos, std::uint32_t o) {
  if (!nm || !nm->uses(node)) return pair_weight(s, m, rep, pos, o);
  const PairOffsets p = pair_offsets(s, rep, pos, o);
  return m.pair_node(nm->at(node), s.material[rep], p.sx, p.sy, s.material[o], p.ox, p.oy);
}

Rgbd node_weight(const Surface& s, const MaterialEval& m, const NodeMaterial* nm, int node, std::uint32_t rep, Vec3 pos,
                 const std::array<double, 6>& C, std::uint32_t o, bool quadrature, std::size_t* evals) {
  if (!quadrature) {
    ++*evals;
    return node_pair_weight(s, m, nm, node, rep, pos, o);
  }
  const Vec3 d = s.pos(o) - pos;
  const double r = length(d);
  const Vec3 u = d * (1 / r);
  const double var_r = u.x * u.x * C[0] + u.y * u.y * C[1] + u.z * u.z * C[2] +
                       2 * (u.x * u.y * C[3] + u.x * u.z * C[4] + u.y * u.z * C[5]);
  const double var_t = std::max(0.0, C[0] + C[1] + C[2] - var_r);
  const double h = std::min(std::sqrt(3 * std::max(var_r, 0.0)), 0.5 * r);
  const Vec3 c = pos - u * std::min(var_t / (2 * r), 0.25 * r);
  const Rgbd w0 = node_pair_weight(s, m, nm, node, rep, c, o), w1 = node_pair_weight(s, m, nm, node, rep, c + u * h, o),
             w2 = node_pair_weight(s, m, nm, node, rep, c - u * h, o);
  *evals += 3;
  Rgbd w;
  for (int k = 0; k < 3; ++k) w[k] = (2.0 / 3.0) * w0[k] + (1.0 / 6.0) * (w1[k] + w2[k]);
  return w;
}

double support_mm(const Surface& s, const MaterialEval& m) {
  return m.support_pixels() * s.geometry.pitch_mm * (1 + 1e-5) + 1e-9;
}

std::vector<Rgbd> reference_walk(const Surface& s, const Octree& t, const MaterialEval& m, const Sources& src,
                                 double eps, bool quadrature, bool window_edges, std::size_t* evaluations,
                                 const NodeMaterial* nm, bool power_cut) {
  const std::size_t n = s.size();
  const double sup = support_mm(s, m), sup2 = sup * sup;
  const bool power = power_cut && eps > 0 && !t.nodes.empty();
  const double e_mean = power ? luminance(src.node[0]) / t.nodes[0].area : 0.0;  // node 0: the root
  std::vector<Rgbd> out(n, Rgbd{0, 0, 0});
  std::size_t evals = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t o = t.order[k];
    const Vec3 po = s.pos(o);
    Rgbd acc{0, 0, 0};
    auto add = [&](const Rgbd& w, const Rgbd& strength) {
      for (int c = 0; c < 3; ++c) acc[c] += w[c] * strength[c];
    };
    int nd = 0;
    while (nd < int(t.nodes.size())) {
      const Octree::Node& node = t.nodes[nd];
      const double gap2 = node.box.dist2(po);
      if (gap2 > sup2) {
        nd = node.skip;
        continue;
      }
      const double p = power ? luminance(src.node[nd]) : 0.0;
      if (power && !(p > 0)) {  // no light on any member: nothing to add
        nd = node.skip;
        continue;
      }
      const Vec3 dn = po - src.pos[nd];
      bool whole = gap2 > 0 && (power ? std::max(p, node.area * e_mean * kPowerFloor) < eps * e_mean * dot(dn, dn)
                                      : node.area < eps * dot(dn, dn));
      if (whole && window_edges) {
        const double inv_pitch = 1 / s.geometry.pitch_mm, rho = 0.5 * length(node.box.extent()) * inv_pitch;
        const std::uint32_t rep = t.order[node.rep];
        double sx, sy, qx, qy;
        plane_offset(s.tangent[rep], s.bitangent[rep], dn, inv_pitch, &sx, &sy);
        plane_offset(s.tangent[o], s.bitangent[o], -dn, inv_pitch, &qx, &qy);
        whole = !m.straddles_edge(s.material[rep], sx, sy, rho) && !m.straddles_edge(s.material[o], qx, qy, rho);
      }
      if (whole) {
        add(node_weight(s, m, nm, nd, t.order[node.rep], src.pos[nd], src.cov[nd], o, quadrature, &evals),
            src.node[nd]);
        nd = node.skip;
        continue;
      }
      if (node.leaf) {
        for (int j = node.begin; j < node.end; ++j) {
          const Vec3 dj = po - s.pos(t.order[j]);
          if (dot(dj, dj) > sup2) continue;
          add(pair_weight(s, m, t.order[j], s.pos(t.order[j]), o), src.vertex[j]);
          ++evals;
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
