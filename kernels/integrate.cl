// Pass 2 of the renderer (paper §V; Jensen & Buhler 2002): the exitance at every vertex,
//   M(x_o) = sum over sources of R^_d(x_s, x_o) * (area-weighted transmitted irradiance of x_s),
// by a stackless walk of an octree in depth-first order (node n's first child is n + 1, its
// subtree ends at skip): a node beyond the support (R sqrt 2 pitch x range edits) is skipped; a
// node the query lies outside of with area / dist^2 < eps is used whole (at its position, with
// its representative vertex's material point and frame); otherwise it is descended, and a leaf's
// vertices are evaluated one by one. eps = 0 is the brute-force reference (every pair in support).
// With POWER (MODE 0), the node's power replaces its area: used whole when max(power, area e / 4)
// / dist^2 < eps e, e the mesh's mean irradiance (the root's), and a node without light is skipped.
// Host routine: src/render/integrate.cpp; double CPU reference: src/render/reference.cpp and
// MaterialEval (src/render/material.cpp).
//
// Defines: KIND (0 ours, 1 SubEdit, 2 measured), W, H, R (sample and window), S (radial knots),
// T (NMF terms; 0 without factors), EDITED (edit maps present), MODE (0: accumulate M, 1: count
// cut entries, 2: write cut entries for relighting), QUAD (1: a node used whole is evaluated by a
// 3-point rule over its spread, 0: once at its position), POWER (1: the power criterion above, MODE
// 0 only; reference_walk's power_cut is its reference), EDGES (1: a node that covers part of the
// window's edge, where R^_d drops to 0, is descended instead of used whole), AVG (1: a node used
// whole reads its members' area-mean material tables node_mat, NODE_VALUES float4 after a flag
// float4 per node, src/render/node_material.hpp; 0: its representative's material point). Tables
// hold R, G, B in one float4, so one profile evaluation serves the three channels
// (src/render/material.hpp).

#if !defined(KIND) || !defined(W) || !defined(H) || !defined(R) || !defined(S) || !defined(T) || \
    !defined(EDITED) || !defined(MODE) || !defined(QUAD) || !defined(EDGES) || !defined(AVG) || !defined(NODE_VALUES)
#error "KIND, W, H, R, S, T, EDITED, MODE, QUAD, EDGES, AVG and NODE_VALUES must be defined"
#endif
#if AVG && KIND == 2
#error "the measured data have no node averages"
#endif

#ifndef POWER
#define POWER 0
#endif
#define NPIX (W * H)
// Luminance weights (the power criterion, the relighting slopes), and the floor of a node's mean irradiance against the
// mesh's (a dim node is judged as if it had 1/4 of the mean: render::kPowerFloor).
#define LUMA ((float3)(0.2126f, 0.7152f, 0.0722f))
#define POWER_FLOOR (1.0f / 4.0f)
#define KWIN ((2 * R + 1) * (2 * R + 1))
// The window covers its pixels' area: |d_x|, |d_y| <= R + 1/2 (an edge pixel's value holds to its
// outer border, and beyond the last knot, R sqrt 2, the profile keeps its last value).
#define WINDOW_HALF (R + 0.5f)

#define MATERIAL_ARGS                                                                                      \
  __global const float *restrict knots, __global const float4 *restrict iso, __global const float4 *restrict F, \
      __global const float4 *restrict Ht, __global const float *restrict edits, __global const float4 *restrict window
#define MATERIAL_PASS knots, iso, F, Ht, edits, window

// Reflects a sample coordinate back into [0, n - 1] (the data ends at the sample's edge).
// Inside the sample (most lookups) fmod's result is |q| itself: skipping the call is exact, and
// PoCL's fmod is a library call that took a quarter of pass 2's CPU time (perf, docs/rendering.md).
static float reflect_into(float q, int n) {
  if (n == 1) return 0.0f;
  q = fabs(q);
  if (q <= n - 1) return q;
  const float period = 2.0f * (n - 1);
  if (q >= period) q = fmod(q, period);  // below one period fmod is the identity too
  return q > n - 1 ? period - q : q;
}

// Piecewise-linear interpolation of the S knot values v (RGB) at radius r (RadialKnots::eval).
static float4 hat_interp(__global const float4* v, __global const float* knots, float r) {
  const float last = knots[S - 1];
  if (r >= last) return v[S - 1];  // the corner pixels' outer halves (the window test bounds r)
  int s = 0;
  for (int k = 1; k < S - 1; ++k) s += r >= knots[k];
  const float t = (r - knots[s]) / (knots[s + 1] - knots[s]);
  return (1.0f - t) * v[s] + t * v[s + 1];
}

#if KIND != 2 && T > 0
// f . h_exit, h_exit bilinear between the four texels' T terms: sum_t f[t] (w00 h00[t] + w10 h10[t] +
// w01 h01[t] + w11 h11[t]). Two terms a step (8 wide): the loop was half of profile()'s CPU time
// (perf); only the order of the float sum changes.
static float4 nmf_dot(__global const float4* f, __global const float4* h00, __global const float4* h10,
                      __global const float4* h01, __global const float4* h11, float w00, float w10, float w01,
                      float w11) {
  float4 acc = (float4)(0.0f);
#if T >= 2
  float8 acc8 = (float8)(0.0f);
  for (int t = 0; t + 1 < T; t += 2) {
    const float8 h =
        w00 * vload8(0, (__global const float*)(h00 + t)) + w10 * vload8(0, (__global const float*)(h10 + t)) +
        w01 * vload8(0, (__global const float*)(h01 + t)) + w11 * vload8(0, (__global const float*)(h11 + t));
    acc8 = fma(vload8(0, (__global const float*)(f + t)), h, acc8);
  }
  acc = acc8.lo + acc8.hi;
#endif
#if T % 2
  acc = fma(f[T - 1], w00 * h00[T - 1] + w10 * h10[T - 1] + w01 * h01[T - 1] + w11 * h11[T - 1], acc);
#endif
  return acc;
}
#endif

#if KIND != 2
// P^_x(e) for all channels at material point m, e already divided by the range scale (eq. 3):
// G_m(|e|) (f_m . h_{m + e}), h bilinear; SubEdit: (sqrt-interpolated G)^2. No albedo scale.
static float4 profile_unscaled(int m, float2 e, MATERIAL_ARGS) {
  if (fabs(e.x) > WINDOW_HALF || fabs(e.y) > WINDOW_HALF) return (float4)(0.0f);
  const float4 g = hat_interp(iso + m * S, knots, length(e));
#if KIND == 1
  return g * g;
#elif T == 0
  return fmax(g, (float4)(0.0f));
#else
  const int x = m % W, y = m / W;
  const float qx = reflect_into(x + e.x, W), qy = reflect_into(y + e.y, H);
  const int x0 = (int)floor(qx), y0 = (int)floor(qy);
  const float tx = qx - x0, ty = qy - y0;
  const int x1 = min(x0 + 1, W - 1), y1 = min(y0 + 1, H - 1);
  __global const float4* h00 = Ht + (y0 * W + x0) * T;
  __global const float4* h10 = Ht + (y0 * W + x1) * T;
  __global const float4* h01 = Ht + (y1 * W + x0) * T;
  __global const float4* h11 = Ht + (y1 * W + x1) * T;
  const float w00 = (1 - tx) * (1 - ty), w10 = tx * (1 - ty), w01 = (1 - tx) * ty, w11 = tx * ty;
  return fmax(g, (float4)(0.0f)) * nmf_dot(F + m * T, h00, h10, h01, h11, w00, w10, w01, w11);
#endif
}

// P^_x(d) with the edit maps of DESIGN §1.4: a / s^2 P_x(d / s), per channel.
static float4 profile(int m, float2 d, MATERIAL_ARGS) {
#if EDITED
  const float4 a = vload4(0, edits + m * 8), inv_s = vload4(1, edits + m * 8);
  if (inv_s.x == inv_s.y && inv_s.y == inv_s.z)  // one range scale for all channels: one lookup
    return a * inv_s.x * inv_s.x * profile_unscaled(m, d * inv_s.x, MATERIAL_PASS);
  const float4 pr = profile_unscaled(m, d * inv_s.x, MATERIAL_PASS), pg = profile_unscaled(m, d * inv_s.y, MATERIAL_PASS),
               pb = profile_unscaled(m, d * inv_s.z, MATERIAL_PASS);
  return a * inv_s * inv_s * (float4)(pr.x, pg.y, pb.z, 0.0f);
#else
  return profile_unscaled(m, d, MATERIAL_PASS);
#endif
}
#else
// Tabulated R_d(x_m, x_m + d), bilinear over the window offsets.
static float4 measured(int m, float2 d, MATERIAL_ARGS) {
  if (fabs(d.x) > WINDOW_HALF || fabs(d.y) > WINDOW_HALF) return (float4)(0.0f);
  const int x = m % W, y = m / W;
  // An exit past the sample's edge has no data: x's response at the mirrored offset (same
  // distance, the direction reflected at the edge) stands for it.
  const float ex = (x + d.x < 0.0f || x + d.x > W - 1) ? -d.x : d.x;
  const float ey = (y + d.y < 0.0f || y + d.y > H - 1) ? -d.y : d.y;
  const int x0 = (int)floor(ex), y0 = (int)floor(ey);
  const float tx = ex - x0, ty = ey - y0;
  const int lox = max(-R, -x), hix = min(R, W - 1 - x), loy = max(-R, -y), hiy = min(R, H - 1 - y);
  const int ax = clamp(x0, lox, hix), bx = clamp(x0 + 1, lox, hix);
  const int ay = clamp(y0, loy, hiy), by = clamp(y0 + 1, loy, hiy);
  __global const float4* w = window + m * KWIN;
  const int side = 2 * R + 1;
  return (1 - tx) * (1 - ty) * w[(ay + R) * side + ax + R] + tx * (1 - ty) * w[(ay + R) * side + bx + R] +
         (1 - tx) * ty * w[(by + R) * side + ax + R] + tx * ty * w[(by + R) * side + bx + R];
}
#endif

// R^_d between source material point ms (offset ds to the query in its sample plane) and query
// material point mo (offset dq to the source): eq. 3 for the models, the symmetrised data for KIND 2.
static float3 pair_rd(int ms, float2 ds, int mo, float2 dq, MATERIAL_ARGS) {
#if KIND == 2
  return 0.5f * (measured(ms, ds, MATERIAL_PASS) + measured(mo, dq, MATERIAL_PASS)).xyz;
#else
  // A source side of 0 (the offset outside the window: a third of brute force's pairs, whose
  // support is the window's circumscribed circle) makes the product 0 whatever the query side is.
  const float4 ps = profile(ms, ds, MATERIAL_PASS);
  if (!(ps.x > 0.0f || ps.y > 0.0f || ps.z > 0.0f)) return (float3)(0.0f);
  const float4 pq = profile(mo, dq, MATERIAL_PASS);
  return sqrt(fmax(ps, (float4)(0.0f)) * fmax(pq, (float4)(0.0f))).xyz;
#endif
}

#if AVG
// The knot interval s and fraction u of radius r (hat_interp's; at or past the last knot: its value).
static int knot_at(__global const float* knots, float r, float* u) {
  if (r >= knots[S - 1]) {
    *u = 1.0f;
    return S - 2;
  }
  int s = 0;
  for (int k = 1; k < S - 1; ++k) s += r >= knots[k];
  *u = (r - knots[s]) / (knots[s + 1] - knots[s]);
  return s;
}

// A node's members as the source, e already divided by the range scale: mean G_j(|e|) times
// (mean f_j . h_exit), h_exit bilinear at the exit from m (the representative's material point),
// from nm = the node's mean tables (ours: mean G[k] then mean f[t]; SubEdit: sqrt of mean P[k]).
static float4 node_source_unscaled(__global const float4* nm, int m, float2 e, MATERIAL_ARGS) {
  if (fabs(e.x) > WINDOW_HALF || fabs(e.y) > WINDOW_HALF) return (float4)(0.0f);
  float u;
  const int s = knot_at(knots, length(e), &u);
#if KIND == 1 || T == 0
  const float4 g = (1.0f - u) * nm[s] + u * nm[s + 1];
#if KIND == 1
  return g * g;
#else
  return fmax(g, (float4)(0.0f));
#endif
#else
  const int x = m % W, y = m / W;
  const float qx = reflect_into(x + e.x, W), qy = reflect_into(y + e.y, H);
  const int x0 = (int)floor(qx), y0 = (int)floor(qy);
  const float tx = qx - x0, ty = qy - y0;
  const int x1 = min(x0 + 1, W - 1), y1 = min(y0 + 1, H - 1);
  __global const float4* h00 = Ht + (y0 * W + x0) * T;
  __global const float4* h10 = Ht + (y0 * W + x1) * T;
  __global const float4* h01 = Ht + (y1 * W + x0) * T;
  __global const float4* h11 = Ht + (y1 * W + x1) * T;
  const float w00 = (1 - tx) * (1 - ty), w10 = tx * (1 - ty), w01 = (1 - tx) * ty, w11 = tx * ty;
  // nm + S: the members' mean f after their mean G. (The exit lookup above repeats profile_unscaled's
  // on purpose: a shared helper for it measured 6-14% slower pass 2 under PoCL 3.1.)
  return fmax((1.0f - u) * nm[s] + u * nm[s + 1], (float4)(0.0f)) *
         nmf_dot(nm + S, h00, h10, h01, h11, w00, w10, w01, w11);
#endif
}

// The node's source side with the edit maps of material point m, as profile() (the node's members
// share them: a node whose members' maps differ is not averaged).
static float4 node_source(__global const float4* nm, int m, float2 d, MATERIAL_ARGS) {
#if EDITED
  const float4 a = vload4(0, edits + m * 8), inv_s = vload4(1, edits + m * 8);
  if (inv_s.x == inv_s.y && inv_s.y == inv_s.z)
    return a * inv_s.x * inv_s.x * node_source_unscaled(nm, m, d * inv_s.x, MATERIAL_PASS);
  const float4 pr = node_source_unscaled(nm, m, d * inv_s.x, MATERIAL_PASS),
               pg = node_source_unscaled(nm, m, d * inv_s.y, MATERIAL_PASS),
               pb = node_source_unscaled(nm, m, d * inv_s.z, MATERIAL_PASS);
  return a * inv_s * inv_s * (float4)(pr.x, pg.y, pb.z, 0.0f);
#else
  return node_source_unscaled(nm, m, d, MATERIAL_PASS);
#endif
}

// R^_d of a node's members (mean tables nm, representative material point ms) to the query (eq. 3).
// The query side is the query's own profile read at the node's position: its lookups for the
// members spread around that point by the node's size only (a blur of second order), whatever the
// members' material points are.
static float3 node_pair_rd(__global const float4* nm, int ms, float2 ds, int mo, float2 dq, MATERIAL_ARGS) {
  const float4 ps = node_source(nm, ms, ds, MATERIAL_PASS);
  if (!(ps.x > 0.0f || ps.y > 0.0f || ps.z > 0.0f)) return (float3)(0.0f);  // as pair_rd
  const float4 pq = profile(mo, dq, MATERIAL_PASS);
  return sqrt(fmax(ps, (float4)(0.0f)) * fmax(pq, (float4)(0.0f))).xyz;
}
#endif

// A 3-D offset in a point's sample plane, in pixels: the direction of its projection onto the
// tangent frame, the length of the 3-D distance (so thin parts transmit like a dipole would).
static float2 plane_offset(float3 t, float3 b, float3 delta, float inv_pitch) {
  const float ld = length(delta);
  if (ld == 0.0f) return (float2)(0.0f);
  const float2 p = (float2)(dot(t, delta), dot(b, delta));
  const float lp = length(p);
  if (lp <= 1e-6f * ld) return (float2)(ld * inv_pitch, 0.0f);
  return p * (ld / lp * inv_pitch);
}

// Whether a node of radius rho (pixels) at offset d (pixels) from material point m covers part of
// the window's edge |d_x| or |d_y| = (R + 1/2) s (s: range scales), where R^_d jumps to 0: one value
// at the node's position would stand for members on both sides of the jump.
static bool straddles_edge(int m, float2 d, float rho, __global const float* edits) {
#if EDITED
  const float4 inv = vload4(1, edits + m * 8);
  const float lo = WINDOW_HALF / fmax(fmax(inv.x, inv.y), inv.z), hi = WINDOW_HALF / fmin(fmin(inv.x, inv.y), inv.z);
#else
  const float lo = WINDOW_HALF, hi = WINDOW_HALF;
#endif
  const float ax = fabs(d.x), ay = fabs(d.y);
  return (ax > lo - rho && ax < hi + rho && ay < hi + rho) || (ay > lo - rho && ay < hi + rho && ax < hi + rho);
}

// R^_d of a node used whole (position np, covariance c0 = xx yy zz, c1 = xy xz yz) to the query at
// po: once at np, or with QUAD the 3-point rule along the direction u to the query, 2/3 R(c) +
// 1/6 (R(c + h u) + R(c - h u)), h = sqrt(3 u.C.u), c = np - u tr(C_perp) / (2 r): second order in
// the node's size (src/render/reference.cpp node_weight is the reference).
// With AVG, the node's mean material tables nm (when its flag is set) stand for its members.
static float3 node_rd(int rep, float3 np, float4 c0, float4 c1, float3 po, float3 to, float3 bo, int mo,
                      float inv_pitch, __global const float4* vt, __global const float4* vb,
                      __global const int* vmat, __global const float4* nm, MATERIAL_ARGS) {
  const int ms = vmat[rep];
  const float3 ts = vt[rep].xyz, bs = vb[rep].xyz;
#if AVG
  const bool avg = nm[0].x != 0.0f;
  nm += 1;
#define NODE_PAIR(dsv, dqv) \
  (avg ? node_pair_rd(nm, ms, dsv, mo, dqv, MATERIAL_PASS) : pair_rd(ms, dsv, mo, dqv, MATERIAL_PASS))
#else
#define NODE_PAIR(dsv, dqv) pair_rd(ms, dsv, mo, dqv, MATERIAL_PASS)
#endif
#if QUAD
  const float3 d = po - np;
  const float r = length(d);
  const float3 u = d / r;
  const float var_r = u.x * u.x * c0.x + u.y * u.y * c0.y + u.z * u.z * c0.z +
                      2.0f * (u.x * u.y * c1.x + u.x * u.z * c1.y + u.y * u.z * c1.z);
  const float var_t = fmax(0.0f, c0.x + c0.y + c0.z - var_r);
  const float h = fmin(sqrt(3.0f * fmax(var_r, 0.0f)), 0.5f * r);
  const float3 c = np - u * fmin(var_t / (2.0f * r), 0.25f * r);
  float3 w = (float3)(0.0f);
  for (int k = 0; k < 3; ++k) {
    const float3 p = c + u * (k == 0 ? 0.0f : (k == 1 ? h : -h));
    const float3 dd = po - p;
    w += (k == 0 ? 2.0f / 3.0f : 1.0f / 6.0f) * NODE_PAIR(plane_offset(ts, bs, dd, inv_pitch), plane_offset(to, bo, -dd, inv_pitch));
  }
  return w;
#else
  const float3 dd = po - np;
  return NODE_PAIR(plane_offset(ts, bs, dd, inv_pitch), plane_offset(to, bo, -dd, inv_pitch));
#endif
#undef NODE_PAIR
}

#if MODE == 2
// An entry: source index, weight R G B and k = d ln R / ds, the weight's change when the source
// moves by s (mm) towards the query (the relighting frame corrects for where the light falls).
#define EMIT(src_index, w, k)                      \
  do {                                             \
    out_src[slot] = (uint)(src_index);             \
    vstore_half4((float4)((w), (k)), slot++, out_w); \
  } while (0)

// R^_d from a source at p (material point ms, frame ts bs) to the query.
static float3 rd_from(int ms, float3 ts, float3 bs, float3 p, float3 po, float3 to, float3 bo, int mo,
                      float inv_pitch, MATERIAL_ARGS) {
  const float3 dd = po - p;
  return pair_rd(ms, plane_offset(ts, bs, dd, inv_pitch), mo, plane_offset(to, bo, -dd, inv_pitch), MATERIAL_PASS);
}
// Its derivative for the source moved along u (central difference over +-h mm).
static float3 rd_slope(int ms, float3 ts, float3 bs, float3 p, float3 u, float h, float3 po, float3 to, float3 bo,
                       int mo, float inv_pitch, MATERIAL_ARGS) {
  return (rd_from(ms, ts, bs, p + h * u, po, to, bo, mo, inv_pitch, MATERIAL_PASS) -
          rd_from(ms, ts, bs, p - h * u, po, to, bo, mo, inv_pitch, MATERIAL_PASS)) /
         (2.0f * h);
}
static float log_slope(float3 w, float3 dw) {  // d ln(luminance) / ds
  const float l = dot(w, LUMA);
  return l > 0.0f ? dot(dw, LUMA) / l : 0.0f;
}
#endif

// MODE 0: M += w S_source. MODE 1/2: an entry (w, source), or, inside an open cut node (relighting
// with eps_cut > 0), w times the piece's area added to that node's entry, which closes with the
// area-weighted mean weight: exact when the irradiance is uniform over the cut node. Node entries
// carry their weight's slope towards the query, so a frame can move them to where the light falls.
__kernel void integrate(const int n, const int n_nodes, __global const float4* restrict vpos,
                        __global const float4* restrict vt, __global const float4* restrict vb,
                        __global const int* restrict vmat, __global const float4* restrict vsrc,
                        __global const float4* restrict node_lo, __global const float4* restrict node_hi,
                        __global const float4* restrict node_pos, __global const int4* restrict node_info,
                        __global const float4* restrict node_mat, const float eps, const float support2, const float inv_pitch, MATERIAL_ARGS,
                        __global float4* restrict out_m, __global int* restrict out_count,
                        __global const int* restrict offsets, __global uint* restrict out_src,
                        __global half* restrict out_w, const int stride, const float eps_cut) {
  const int o = get_global_id(0) * stride;  // stride > 1: a subset of the queries (benchmarks)
  if (o >= n) return;
  const float3 po = vpos[o].xyz;
  const float3 to = vt[o].xyz, bo = vb[o].xyz;
  const int mo = vmat[o];
  float3 acc = (float3)(0.0f);
  int count = 0;
#if MODE == 2
  int slot = offsets[o];
#endif
#if MODE != 0
  int cut = -1, cut_end = 0, cut_pieces = 0;  // the open cut node, the end of its subtree, pieces in it
  float cut_area = 0.0f;
  float3 cut_w = (float3)(0.0f), cut_dw = (float3)(0.0f), cut_u = (float3)(0.0f);
  const float h = 0.5f / inv_pitch;  // half a pixel: the step of the weights' slope
#endif
#if POWER && MODE == 0
  // eps e: the power criterion's bound; e = the root's power over its area (node 0 is the root).
  const float e_mean = dot(vsrc[n].xyz, LUMA) / node_lo[0].w, eps_power = eps * e_mean;
#endif
  int nd = 0;
  while (true) {
#if MODE != 0
    if (cut >= 0 && nd >= cut_end) {  // leaving the cut node's subtree: its entry, if anything was in reach
#if MODE == 2
      if (cut_pieces > 0) EMIT(n + cut, cut_w / cut_area, log_slope(cut_w, cut_dw));
#else
      if (cut_pieces > 0) ++count;
#endif
      cut = -1;
    }
#endif
    if (nd >= n_nodes) break;
    const float4 lo = node_lo[nd], hi = node_hi[nd];
    const int4 info = node_info[nd];  // skip, first vertex, leaf vertex count (0: interior), representative
    const float3 gap = fmax(fmax(lo.xyz - po, po - hi.xyz), (float3)(0.0f));
    const float gap2 = dot(gap, gap);
    if (gap2 > support2) {  // beyond the profile's support: R^_d = 0 for every vertex inside
      nd = info.x;
      continue;
    }
    const float3 np = node_pos[3 * nd].xyz;
    const int rep = info.w;
    const float3 dn = po - np;
#if MODE != 0
    if (cut < 0 && gap2 > 0.0f && lo.w < eps_cut * dot(dn, dn)) {  // opens a cut node
      cut = nd, cut_end = info.x, cut_area = lo.w, cut_w = (float3)(0.0f), cut_pieces = 0;
#if MODE == 2
      cut_dw = (float3)(0.0f);
      cut_u = normalize(dn);
#endif
    }
#endif
#if POWER && MODE == 0
    // Where a node's light is weak its error weighs little in the sum and it is used whole sooner;
    // a node whose members receive no light adds nothing: skipped (exact).
    const float power = dot(vsrc[n + nd].xyz, LUMA);
    if (eps > 0.0f && !(power > 0.0f)) {
      nd = info.x;
      continue;
    }
    bool whole = gap2 > 0.0f && fmax(power, lo.w * e_mean * POWER_FLOOR) < eps_power * dot(dn, dn);
#else
    bool whole = gap2 > 0.0f && lo.w < eps * dot(dn, dn);
#endif
#if EDGES
    if (whole) {
      const float rho = 0.5f * length(hi.xyz - lo.xyz) * inv_pitch;
      whole = !straddles_edge(vmat[rep], plane_offset(vt[rep].xyz, vb[rep].xyz, dn, inv_pitch), rho, edits) &&
              !straddles_edge(mo, plane_offset(to, bo, -dn, inv_pitch), rho, edits);
    }
#endif
    if (whole) {  // used whole
#if MODE != 1
      const float3 w = node_rd(rep, np, node_pos[3 * nd + 1], node_pos[3 * nd + 2], po, to, bo, mo, inv_pitch, vt,
                               vb, vmat, node_mat + nd * (1 + NODE_VALUES), MATERIAL_PASS);
#endif
#if MODE == 0
      acc += w * vsrc[n + nd].xyz;
      count += QUAD ? 3 : 1;  // evaluations
#elif MODE == 1
      if (cut >= 0) ++cut_pieces;
      else ++count;
#else
      {
        const float3 u = cut >= 0 ? cut_u : normalize(dn);
        const float3 dw = rd_slope(vmat[rep], vt[rep].xyz, vb[rep].xyz, np, u, h, po, to, bo, mo, inv_pitch, MATERIAL_PASS);
        if (cut >= 0) {
          cut_w += w * lo.w, cut_dw += dw * lo.w, ++cut_pieces;
        } else {
          EMIT(n + nd, w, log_slope(w, dw));
        }
      }
#endif
      nd = info.x;
      continue;
    }
    if (info.z > 0) {  // leaf: every vertex inside the support on its own
      for (int j = info.y; j < info.y + info.z; ++j) {
        const float4 pj = vpos[j];
        const float3 dj = po - pj.xyz;
        if (dot(dj, dj) > support2) continue;
#if MODE != 1
        const float3 w = pair_rd(vmat[j], plane_offset(vt[j].xyz, vb[j].xyz, dj, inv_pitch), mo,
                                 plane_offset(to, bo, -dj, inv_pitch), MATERIAL_PASS);
#endif
#if MODE == 0
        acc += w * vsrc[j].xyz;
        ++count;
#elif MODE == 1
        if (cut >= 0) ++cut_pieces;
        else ++count;
#else
        if (cut >= 0) {
          const float3 dw = rd_slope(vmat[j], vt[j].xyz, vb[j].xyz, pj.xyz, cut_u, h, po, to, bo, mo, inv_pitch,
                                     MATERIAL_PASS);
          cut_w += w * pj.w, cut_dw += dw * pj.w, ++cut_pieces;
        } else {
          EMIT(j, w, 0.0f);  // a vertex sits where it is: no correction
        }
#endif
      }
      nd = info.x;
      continue;
    }
    ++nd;  // descend: the first child follows its parent
  }
#if MODE == 0
  out_m[o] = (float4)(acc, 0.0f);
#endif
#if MODE != 2
  out_count[o] = count;
#endif
}

// Relighting (MODE 2's entries fixed): M(x_o) = sum of cached weights x current source strengths.
// Weights are stored as half (12 bytes an entry with the index): R^_d to 3 significant digits,
// far below the hierarchy's own error. A node entry's weight is taken at the node's irradiance-
// weighted position of this frame, to first order: w (1 + k (shift . u)), shift = that position
// minus the area centroid the weight was computed at, u = the direction to the query.
__kernel void apply_cut(const int n, __global const int* restrict offsets, __global const uint* restrict src,
                        __global const half* restrict w, __global const float4* restrict vsrc,
                        __global const float4* restrict vpos, __global const float4* restrict centroid,
                        __global const float4* restrict shift, __global float4* restrict out_m) {
  const int o = get_global_id(0);
  if (o >= n) return;
  const float3 po = vpos[o].xyz;
  float3 acc = (float3)(0.0f);
  const int end = offsets[o + 1];
  for (int e = offsets[o]; e < end; ++e) {
    const uint s = src[e];
    const float4 we = vload_half4(e, w);
    float f = 1.0f;
    if (s >= (uint)n && we.w != 0.0f) {
      const int nd = (int)s - n;
      const float3 u = normalize(po - centroid[nd].xyz);
      f = clamp(1.0f + we.w * dot(shift[nd].xyz, u), 0.0f, 2.0f);
    }
    acc = fma(we.xyz * f, vsrc[s].xyz, acc);
  }
  out_m[o] = (float4)(acc, 0.0f);
}

// R^_d of given pairs (material points and offsets): the material functions on their own, for the
// test against MaterialEval::pair (src/render/material.cpp).
__kernel void eval_pairs(const int n, __global const int* restrict ms, __global const float2* restrict ds,
                         __global const int* restrict mo, __global const float2* restrict dq, MATERIAL_ARGS,
                         __global float4* restrict out) {
  const int i = get_global_id(0);
  if (i >= n) return;
  out[i] = (float4)(pair_rd(ms[i], ds[i], mo[i], dq[i], MATERIAL_PASS), 0.0f);
}
