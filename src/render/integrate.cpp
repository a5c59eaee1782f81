// Pass 2 host side: the octree and sorted vertex arrays on the device, the integrate.cl launch
// (hierarchical or brute force), the exit term, and the relighting cache (cut and weights kept,
// each frame a sparse weighted sum).
#include <chrono>
#include <cmath>
#include <limits>

#include "lucent/error.hpp"
#include "render/lights.hpp"
#include "render/pass2.hpp"
#include "render/renderer_impl.hpp"

namespace lucent {

using render::Vec3;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void push4(std::vector<float>& v, Vec3 a, float w) {
  v.insert(v.end(), {float(a.x), float(a.y), float(a.z), w});
}

// Device copies of one material's tables (a 16-byte placeholder for the ones its kind lacks).
struct DeviceTables {
  render::MaterialTables host;
  cl::Buffer knots, iso, F, Ht, edits, window;
  DeviceTables(cl::Runtime& rt, const RenderMaterial& m) : host(render::pack_material(m)) {
    auto up = [&](const std::vector<float>& v) {
      static const std::vector<float> dummy(4, 0.0f);
      return rt.upload(v.empty() ? dummy : v, CL_MEM_READ_ONLY);
    };
    knots = up(host.knots), iso = up(host.iso), F = up(host.F), Ht = up(host.Ht), edits = up(host.edits),
    window = up(host.window);
  }
};

// The node-evaluation defines: quadrature, window edges and the material averages (AVG where nm,
// the averages the options asked for, has any for this material).
std::string quad_define(const IntegratorOptions& o, const render::NodeMaterial* nm) {
  const bool avg = nm && !nm->empty();
  return std::string(o.node_quadrature ? " -DQUAD=1" : " -DQUAD=0") + (o.window_edges ? " -DEDGES=1" : " -DEDGES=0") +
         (o.power_cut ? " -DPOWER=1" : " -DPOWER=0") +
         (avg ? " -DAVG=1 -DNODE_VALUES=" + std::to_string(nm->values) : " -DAVG=0 -DNODE_VALUES=0");
}

void check_geometry(const render::Surface& s, const RenderMaterial& m) {
  const MaterialGeometry g = render::checked_geometry(m), h = s.geometry;
  if (g.width != h.width || g.height != h.height || g.radius != h.radius || g.pitch_mm != h.pitch_mm)
    throw InputError("", m.label.empty() ? "material" : m.label,
                     "sample geometry " + std::to_string(g.width) + "x" + std::to_string(g.height) + " R " +
                         std::to_string(g.radius) + " differs from the one the renderer was built for (" +
                         std::to_string(h.width) + "x" + std::to_string(h.height) + " R " + std::to_string(h.radius) +
                         ")");
}

// Area x irradiance per sorted vertex, then per node.
void upload_strengths(cl::Runtime& rt, const render::Sources& src, cl::Buffer& vsrc) {
  std::vector<float> s;
  s.reserve((src.vertex.size() + src.node.size()) * 4);
  for (const auto& v : src.vertex) s.insert(s.end(), {float(v[0]), float(v[1]), float(v[2]), 0.0f});
  for (const auto& v : src.node) s.insert(s.end(), {float(v[0]), float(v[1]), float(v[2]), 0.0f});
  if (vsrc.bytes() != s.size() * 4) vsrc = rt.alloc(s.size() * 4, CL_MEM_READ_ONLY);
  rt.write(vsrc, s.data(), s.size() * 4);
}

// The strengths, and the node positions and covariances.
void upload_sources(cl::Runtime& rt, const render::Sources& src, cl::Buffer& vsrc, cl::Buffer& npos) {
  upload_strengths(rt, src, vsrc);
  std::vector<float> p;
  for (std::size_t i = 0; i < src.pos.size(); ++i) {  // position, covariance xx yy zz, xy xz yz
    const auto& c = src.cov[i];
    push4(p, src.pos[i], 0.0f);
    p.insert(p.end(), {float(c[0]), float(c[1]), float(c[2]), 0.0f, float(c[3]), float(c[4]), float(c[5]), 0.0f});
  }
  if (npos.bytes() != p.size() * 4) npos = rt.alloc(p.size() * 4, CL_MEM_READ_ONLY);
  rt.write(npos, p.data(), p.size() * 4);
}

}  // namespace

void Renderer::Impl::ensure_octree(int leaf) {
  if (octree && leaf_size == leaf) return;
  octree = render::build_octree(surface, leaf);
  leaf_size = leaf;
  const render::Octree& t = *octree;
  std::vector<float> p, tv, bv, lo, hi;
  std::vector<int> mat, info;
  for (std::uint32_t v : t.order) {
    push4(p, surface.pos(v), float(surface.area[v]));
    push4(tv, surface.tangent[v], 0.0f);
    push4(bv, surface.bitangent[v], 0.0f);
    mat.push_back(surface.material[v]);
  }
  for (const auto& n : t.nodes) {
    const Vec3 pad = (n.box.extent() + Vec3{1, 1, 1} * 1e-6) * 1e-6;  // float boxes never shrink
    push4(lo, n.box.lo - pad, float(n.area));
    push4(hi, n.box.hi + pad, 0.0f);
    info.insert(info.end(), {n.skip, n.begin, n.leaf ? n.end - n.begin : 0, n.rep});
  }
  vpos = rt().upload(p, CL_MEM_READ_ONLY);
  vt = rt().upload(tv, CL_MEM_READ_ONLY);
  vb = rt().upload(bv, CL_MEM_READ_ONLY);
  vmat = rt().upload(mat, CL_MEM_READ_ONLY);
  node_lo = rt().upload(lo, CL_MEM_READ_ONLY);
  node_hi = rt().upload(hi, CL_MEM_READ_ONLY);
  node_info = rt().upload(info, CL_MEM_READ_ONLY);
  pass2_static_bytes =
      vpos.bytes() + vt.bytes() + vb.bytes() + vmat.bytes() + node_lo.bytes() + node_hi.bytes() + node_info.bytes();
  node_mat.reset();  // built for the old octree
}

const render::NodeMaterial* Renderer::Impl::node_material(const RenderMaterial& m, const IntegratorOptions& o,
                                                          double* built_seconds) {
  *built_seconds = 0;
  if (!o.material_average) return nullptr;  // nothing to build or hash
  const std::uint64_t key = render::material_fingerprint(m);
  if (node_mat && node_mat_key == key) return &*node_mat;
  const auto t0 = std::chrono::steady_clock::now();
  node_mat = render::build_node_material(surface, *octree, m);
  node_mat_key = key;
  node_mat_buf = rt().upload(node_mat->packed(), CL_MEM_READ_ONLY);
  node_mat_seconds = *built_seconds = seconds_since(t0);
  return &*node_mat;
}

Pass2Result Renderer::integrate(const RenderMaterial& material, const std::vector<Rgbf>& E, const IntegratorOptions& o,
                                const CameraFrame& camera, double ior) {
  Impl& im = *impl_;
  const render::Surface& s = im.surface;
  check_geometry(s, material);
  if (E.size() != s.size()) throw InputError("", "irradiance", "one value per vertex expected");
  if (!(o.epsilon >= 0) || !std::isfinite(o.epsilon)) throw InputError("", "epsilon", "must be finite and >= 0");
  if (o.leaf_size < 1 || o.leaf_size > 64) throw InputError("", "leaf_size", "must lie in 1 .. 64");
  if (o.query_stride < 1) throw InputError("", "query_stride", "must be >= 1");
  if (!(o.cut_epsilon >= 0) || !std::isfinite(o.cut_epsilon)) throw InputError("", "cut_epsilon", "must be >= 0");
  Pass2Result r;
  auto t0 = std::chrono::steady_clock::now();
  const bool had = im.octree && im.leaf_size == o.leaf_size;
  im.ensure_octree(o.leaf_size);
  r.octree_seconds = had ? 0.0 : im.octree->seconds;
  const render::Octree& t = *im.octree;
  cl::Runtime& rt = im.rt();
  const render::MaterialEval eval(material);
  DeviceTables dt(rt, material);
  const bool brute = o.method == Integrator::BruteForce;
  const render::NodeMaterial* nm = im.node_material(material, o, &r.node_material_seconds);
  t0 = std::chrono::steady_clock::now();
  const render::Sources src = render::make_sources(s, t, E, o.irradiance_weighted && !brute);
  cl::Buffer vsrc, npos;
  upload_sources(rt, src, vsrc, npos);
  const int n = int(s.size());
  cl::Buffer out = rt.alloc(std::size_t(n) * 16), counts = rt.alloc(std::size_t(n) * 4), dummy = rt.alloc(16);
  cl::Kernel k = rt.kernel("integrate.cl", "integrate", dt.host.defines + quad_define(o, nm) + " -DMODE=0");
  const double sup = render::support_mm(s, eval);
  k.args(n, int(t.nodes.size()), im.vpos, im.vt, im.vb, im.vmat, vsrc, im.node_lo, im.node_hi, npos, im.node_info,
         nm ? im.node_mat_buf : dummy, float(brute ? 0.0 : o.epsilon), float(sup * sup), float(1 / s.geometry.pitch_mm),
         dt.knots, dt.iso, dt.F, dt.Ht, dt.edits, dt.window, out, counts, dummy, dummy, dummy, o.query_stride, 0.0f);
  rt.fill_zero(out);
  rt.fill_zero(counts);
  const std::size_t queries = (std::size_t(n) + std::size_t(o.query_stride) - 1) / std::size_t(o.query_stride);
  rt.launch(k, cl::round_up(queries, im.local_size()), im.local_size());
  std::vector<float> m(std::size_t(n) * 4);
  std::vector<int> cnt(n);
  rt.read(out, m);
  rt.read(counts, cnt);
  r.seconds = seconds_since(t0);
  r.exitance.resize(n);
  for (int k2 = 0; k2 < n; ++k2) {
    r.exitance[t.order[k2]] = {m[4 * k2], m[4 * k2 + 1], m[4 * k2 + 2]};
    r.evaluations += std::size_t(cnt[k2]);
  }
  r.octree_nodes = t.nodes.size();
  r.octree_bytes = t.bytes();
  r.node_material_bytes = nm ? im.node_mat_buf.bytes() : 0;
  r.device_bytes = im.pass2_static_bytes + dt.host.bytes() + vsrc.bytes() + npos.bytes() + out.bytes() +
                   counts.bytes() + r.node_material_bytes;
  // Exit: L = M / pi, times F_t(theta_o) / Fbar_t (eq. 1's F_o, normalised so M is kept).
  const double fbar = render::diffuse_transmittance(ior);
  const Vec3 eye = s.to_mm(Vec3{camera.eye.x, camera.eye.y, camera.eye.z});
  r.radiance.resize(n);
  for (int v = 0; v < n; ++v) {
    double f = 1 / 3.141592653589793;
    if (o.exit_fresnel) {
      const double co = dot(s.normal(v), normalize(eye - s.pos(v)));
      f *= co > 0 ? render::fresnel_transmittance(co, ior) / fbar : 0.0;
    }
    for (int c = 0; c < 3; ++c) r.radiance[v][c] = float(r.exitance[v][c] * f);
  }
  return r;
}

std::vector<std::array<double, 3>> Renderer::integrate_reference(const RenderMaterial& material,
                                                                 const std::vector<Rgbf>& E,
                                                                 const IntegratorOptions& o) {
  Impl& im = *impl_;
  check_geometry(im.surface, material);
  im.ensure_octree(o.leaf_size);
  const render::MaterialEval eval(material);
  const bool brute = o.method == Integrator::BruteForce;
  const render::Sources src = render::make_sources(im.surface, *im.octree, E, o.irradiance_weighted && !brute);
  std::optional<render::NodeMaterial> nm;
  if (o.material_average) nm = render::build_node_material(im.surface, *im.octree, material);
  return render::reference_walk(im.surface, *im.octree, eval, src, brute ? 0.0 : o.epsilon, o.node_quadrature,
                                o.window_edges, nullptr, nm && !nm->empty() ? &*nm : nullptr, o.power_cut);
}

IntegratorOptions relight_options() {
  IntegratorOptions o;
  o.cut_epsilon = 0.15;
  o.irradiance_weighted = false;
  o.power_cut = false;  // the cut must serve every light: by area (the kernel's MODE 1/2 ignore it)
  // Measured on the dragon: 0.970% RMS with the representatives' material points, 0.985% with the
  // node averages (docs/rendering.md): the cache keeps the representatives.
  o.material_average = false;
  return o;
}

// ---- relighting ----------------------------------------------------------------------------------

struct RelightCache::Impl {
  Renderer::Impl* r = nullptr;
  cl::Buffer offsets, src, weights, vsrc, npos, out, centroid, shift;
  cl::Kernel apply;
  std::size_t count = 0;
  double build_s = 0;
};

RelightCache::RelightCache(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RelightCache::~RelightCache() = default;
std::size_t RelightCache::entries() const {
  return impl_->count;
}
double RelightCache::build_seconds() const {
  return impl_->build_s;
}
std::size_t RelightCache::device_bytes() const {
  return impl_->offsets.bytes() + impl_->src.bytes() + impl_->weights.bytes() + impl_->vsrc.bytes() +
         impl_->npos.bytes() + impl_->out.bytes() + impl_->centroid.bytes() + impl_->shift.bytes() +
         impl_->r->pass2_static_bytes;
}

std::unique_ptr<RelightCache> Renderer::relight_cache(const RenderMaterial& material, const IntegratorOptions& o) {
  Impl& im = *impl_;
  check_geometry(im.surface, material);
  const auto t0 = std::chrono::steady_clock::now();
  im.ensure_octree(o.leaf_size);
  const render::Octree& t = *im.octree;
  cl::Runtime& rt = im.rt();
  const render::MaterialEval eval(material);
  DeviceTables dt(rt, material);
  double nm_s = 0;
  const render::NodeMaterial* nm = im.node_material(material, o, &nm_s);
  auto c = std::make_unique<RelightCache::Impl>();
  c->r = &im;
  // Area centroids: node positions, hence the weights, do not depend on the light.
  const render::Sources src = render::make_sources(im.surface, t, std::vector<Rgbf>(im.surface.size()), false);
  upload_sources(rt, src, c->vsrc, c->npos);
  const int n = int(im.surface.size());
  const double sup = render::support_mm(im.surface, eval);
  const float eps = float(o.method == Integrator::BruteForce ? 0.0 : o.epsilon);
  cl::Buffer counts = rt.alloc(std::size_t(n) * 4), dummy = rt.alloc(16);
  const std::size_t local = im.local_size(), global = cl::round_up(std::size_t(n), local);
  auto set = [&](cl::Kernel& k, const cl::Buffer& out_count, const cl::Buffer& offs, const cl::Buffer& src_b,
                 const cl::Buffer& w_b) {
    k.args(n, int(t.nodes.size()), im.vpos, im.vt, im.vb, im.vmat, c->vsrc, im.node_lo, im.node_hi, c->npos,
           im.node_info, nm ? im.node_mat_buf : dummy, eps, float(sup * sup), float(1 / im.surface.geometry.pitch_mm),
           dt.knots, dt.iso, dt.F, dt.Ht, dt.edits, dt.window, dummy, out_count, offs, src_b, w_b, 1,
           float(o.cut_epsilon));
  };
  cl::Kernel kc = rt.kernel("integrate.cl", "integrate", dt.host.defines + quad_define(o, nm) + " -DMODE=1");
  set(kc, counts, dummy, dummy, dummy);
  rt.launch(kc, global, local);
  std::vector<int> cnt(n);
  rt.read(counts, cnt);
  std::vector<int> offs(std::size_t(n) + 1, 0);
  std::size_t total = 0;
  for (int v = 0; v < n; ++v) {
    total += std::size_t(cnt[v]);
    if (total > std::size_t(std::numeric_limits<int>::max()))
      throw Error("relighting cache: more than 2^31 entries (raise epsilon)");
    offs[v + 1] = int(total);
  }
  c->count = total;
  c->offsets = rt.upload(offs, CL_MEM_READ_ONLY);
  c->src = rt.alloc(std::max<std::size_t>(16, total * 4));
  c->weights = rt.alloc(std::max<std::size_t>(16, total * 8));
  cl::Kernel kw = rt.kernel("integrate.cl", "integrate", dt.host.defines + quad_define(o, nm) + " -DMODE=2");
  set(kw, dummy, c->offsets, c->src, c->weights);
  rt.launch(kw, global, local);
  c->apply = rt.kernel("integrate.cl", "apply_cut", dt.host.defines + quad_define(o, nm) + " -DMODE=0");
  std::vector<float> cen;
  for (const auto& nd : t.nodes) push4(cen, nd.centroid, 0.0f);  // where the node weights were taken
  c->centroid = rt.upload(cen, CL_MEM_READ_ONLY);
  c->shift = rt.alloc(cen.size() * 4, CL_MEM_READ_ONLY);
  c->out = rt.alloc(std::size_t(n) * 16);
  rt.finish();
  c->build_s = seconds_since(t0);
  return std::make_unique<RelightCache>(std::move(c));
}

std::vector<Rgbf> RelightCache::exitance(const std::vector<Rgbf>& E, double* seconds) {
  Impl& c = *impl_;
  const render::Surface& s = c.r->surface;
  if (E.size() != s.size()) throw InputError("", "irradiance", "one value per vertex expected");
  const auto t0 = std::chrono::steady_clock::now();
  cl::Runtime& rt = c.r->rt();
  const render::Octree& t = *c.r->octree;
  // Where the light falls this frame: each node's irradiance-weighted position against its centroid.
  const render::Sources src = render::make_sources(s, t, E, true);
  upload_strengths(rt, src, c.vsrc);
  std::vector<float> sh;
  sh.reserve(t.nodes.size() * 4);
  for (std::size_t k = 0; k < t.nodes.size(); ++k) push4(sh, src.pos[k] - t.nodes[k].centroid, 0.0f);
  rt.write(c.shift, sh.data(), sh.size() * 4);
  const int n = int(s.size());
  c.apply.args(n, c.offsets, c.src, c.weights, c.vsrc, c.r->vpos, c.centroid, c.shift, c.out);
  rt.launch(c.apply, cl::round_up(std::size_t(n), c.r->local_size()), c.r->local_size());
  std::vector<float> m(std::size_t(n) * 4);
  rt.read(c.out, m);
  std::vector<Rgbf> res(n);
  for (int k = 0; k < n; ++k) res[t.order[k]] = {m[4 * k], m[4 * k + 1], m[4 * k + 2]};
  if (seconds) *seconds = seconds_since(t0);
  return res;
}

std::vector<Rgbf> render::device_pairs(const Context& ctx, const RenderMaterial& m, const std::vector<PairQuery>& q) {
  cl::Runtime& rt = *ctx.runtime();
  DeviceTables dt(rt, m);
  const int n = int(q.size());
  std::vector<int> ms(n), mo(n);
  std::vector<float> ds(2 * std::size_t(n)), dq(2 * std::size_t(n));
  for (int i = 0; i < n; ++i) {
    ms[i] = q[i].ms, mo[i] = q[i].mo;
    ds[2 * i] = q[i].dsx, ds[2 * i + 1] = q[i].dsy, dq[2 * i] = q[i].dqx, dq[2 * i + 1] = q[i].dqy;
  }
  cl::Buffer bms = rt.upload(ms), bmo = rt.upload(mo), bds = rt.upload(ds), bdq = rt.upload(dq);
  cl::Buffer out = rt.alloc(std::size_t(n) * 16);
  cl::Kernel k =
      rt.kernel("integrate.cl", "eval_pairs", dt.host.defines + " -DQUAD=0 -DEDGES=0 -DAVG=0 -DNODE_VALUES=0 -DMODE=0");
  k.args(n, bms, bds, bmo, bdq, dt.knots, dt.iso, dt.F, dt.Ht, dt.edits, dt.window, out);
  rt.launch(k, cl::round_up(std::size_t(n), 64), 64);
  std::vector<float> v(std::size_t(n) * 4);
  rt.read(out, v);
  std::vector<Rgbf> r(n);
  for (int i = 0; i < n; ++i) r[i] = {v[4 * i], v[4 * i + 1], v[4 * i + 2]};
  return r;
}

double relative_rms(const std::vector<Rgbf>& a, const std::vector<Rgbf>& b) {
  double num = 0, den = 0;
  const std::size_t n = std::min(a.size(), b.size());
  for (std::size_t v = 0; v < n; ++v)
    for (int c = 0; c < 3; ++c) {
      const double d = double(a[v][c]) - b[v][c];
      num += d * d;
      den += double(b[v][c]) * b[v][c];
    }
  return den > 0 ? std::sqrt(num / den) : (num > 0 ? 1.0 : 0.0);
}

}  // namespace lucent
