// Pass 2 of the renderer (paper §V; Jensen & Buhler 2002): the exitance at every vertex,
//   M(x_o) = sum over sources of R^_d(x_s, x_o) * (area-weighted transmitted irradiance of x_s),
// by a stackless walk of an octree in depth-first order (node n's first child is n + 1, its
// subtree ends at skip): a node beyond the support (R sqrt 2 pitch x range edits) is skipped; a
// node the query lies outside of with area / dist^2 < eps is used whole (at its position, with
// its representative vertex's material point and frame); otherwise it is descended, and a leaf's
// vertices are evaluated one by one. eps = 0 is the brute-force reference (every pair in support).
// Host routine: src/render/integrate.cpp; double CPU reference: src/render/reference.cpp and
// MaterialEval (src/render/material.cpp).
//
// Defines: KIND (0 ours, 1 SubEdit, 2 measured), W, H, R (sample and window), S (radial knots),
// TP (NMF terms padded to a multiple of 4; 0 without factors), EDITED (edit maps present),
// MODE (0: accumulate M, 1: count cut entries, 2: write cut entries for relighting).

#if !defined(KIND) || !defined(W) || !defined(H) || !defined(R) || !defined(S) || !defined(TP) || \
    !defined(EDITED) || !defined(MODE)
#error "KIND, W, H, R, S, TP, EDITED and MODE must be defined"
#endif

#define NPIX (W * H)
#define KWIN ((2 * R + 1) * (2 * R + 1))
#define WINDOW_SLACK 1e-3f  // pixels: |d| up to R + slack still counts as inside the window

#define MATERIAL_ARGS                                                                                   \
  __global const float *restrict knots, __global const float *restrict iso, __global const float *restrict F, \
      __global const float *restrict Ht, __global const float *restrict edits, __global const float4 *restrict window
#define MATERIAL_PASS knots, iso, F, Ht, edits, window

// Reflects a sample coordinate back into [0, n - 1] (the data ends at the sample's edge).
static float reflect_into(float q, int n) {
  if (n == 1) return 0.0f;
  const float period = 2.0f * (n - 1);
  q = fmod(fabs(q), period);
  return q > n - 1 ? period - q : q;
}

// Piecewise-linear interpolation of the S knot values v at radius r (model.hpp RadialKnots::eval).
static float hat_interp(__global const float* v, __global const float* knots, float r) {
  const float last = knots[S - 1];
  if (r >= last) return r <= last * 1.000001f ? v[S - 1] : 0.0f;
  int s = 0;
  for (int k = 1; k < S - 1; ++k) s += r >= knots[k];
  const float t = (r - knots[s]) / (knots[s + 1] - knots[s]);
  return (1.0f - t) * v[s] + t * v[s + 1];
}

#if KIND != 2
// P^_x(d) of channel c at material point m (eq. 3 with the edit maps of DESIGN §1.4):
// a / s^2 G_m(|d / s|) (f_m . h_{m + d / s}), h bilinear; SubEdit: a / s^2 (sqrt-interpolated G)^2.
static float profile(int c, int m, float2 d, MATERIAL_ARGS) {
#if EDITED
  const float a = edits[m * 8 + c], inv_s = edits[m * 8 + 4 + c];
#else
  const float a = 1.0f, inv_s = 1.0f;
#endif
  const float2 e = d * inv_s;
  if (fabs(e.x) > R + WINDOW_SLACK || fabs(e.y) > R + WINDOW_SLACK) return 0.0f;
  const float g = hat_interp(iso + (c * NPIX + m) * S, knots, length(e));
  const float scale = a * inv_s * inv_s;
#if KIND == 1
  return scale * g * g;
#elif TP == 0
  return scale * fmax(g, 0.0f);
#else
  const int x = m % W, y = m / W;
  const float qx = reflect_into(x + e.x, W), qy = reflect_into(y + e.y, H);
  const int x0 = (int)floor(qx), y0 = (int)floor(qy);
  const float tx = qx - x0, ty = qy - y0;
  const int x1 = min(x0 + 1, W - 1), y1 = min(y0 + 1, H - 1);
  __global const float* h00 = Ht + (c * NPIX + y0 * W + x0) * TP;
  __global const float* h10 = Ht + (c * NPIX + y0 * W + x1) * TP;
  __global const float* h01 = Ht + (c * NPIX + y1 * W + x0) * TP;
  __global const float* h11 = Ht + (c * NPIX + y1 * W + x1) * TP;
  __global const float* f = F + (c * NPIX + m) * TP;
  const float w00 = (1 - tx) * (1 - ty), w10 = tx * (1 - ty), w01 = (1 - tx) * ty, w11 = tx * ty;
  float4 acc = (float4)(0.0f);
  for (int v = 0; v < TP / 4; ++v) {
    const float4 h = w00 * vload4(v, h00) + w10 * vload4(v, h10) + w01 * vload4(v, h01) + w11 * vload4(v, h11);
    acc = fma(vload4(v, f), h, acc);
  }
  return scale * fmax(g, 0.0f) * (acc.x + acc.y + acc.z + acc.w);
#endif
}
#else
// Tabulated R_d(x_m, x_m + d), bilinear over the window offsets.
static float4 measured(int m, float2 d, MATERIAL_ARGS) {
  if (fabs(d.x) > R + WINDOW_SLACK || fabs(d.y) > R + WINDOW_SLACK) return (float4)(0.0f);
  const int x = m % W, y = m / W;
  const float ex = reflect_into(x + d.x, W) - x, ey = reflect_into(y + d.y, H) - y;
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
  float r[3];
  for (int c = 0; c < 3; ++c)
    r[c] = sqrt(fmax(profile(c, ms, ds, MATERIAL_PASS), 0.0f) * fmax(profile(c, mo, dq, MATERIAL_PASS), 0.0f));
  return (float3)(r[0], r[1], r[2]);
#endif
}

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

__kernel void integrate(const int n, const int n_nodes, __global const float4* restrict vpos,
                        __global const float4* restrict vt, __global const float4* restrict vb,
                        __global const int* restrict vmat,
                        __global const float4* restrict vsrc, __global const float4* restrict node_lo,
                        __global const float4* restrict node_hi, __global const float4* restrict node_pos,
                        __global const int4* restrict node_info, const float eps, const float support2,
                        const float inv_pitch, MATERIAL_ARGS, __global float4* restrict out_m,
                        __global int* restrict out_count, __global const int* restrict offsets,
                        __global uint4* restrict out_entries) {
  const int o = get_global_id(0);
  if (o >= n) return;
  const float3 po = vpos[o].xyz;
  const float3 to = vt[o].xyz, bo = vb[o].xyz;
  const int mo = vmat[o];
  float3 acc = (float3)(0.0f);
  int count = 0;
#if MODE == 2
  int slot = offsets[o];
#endif
  int nd = 0;
  while (nd < n_nodes) {
    const float4 lo = node_lo[nd], hi = node_hi[nd];
    const int4 info = node_info[nd];  // skip, first vertex, leaf vertex count (0: interior), representative
    const float3 gap = fmax(fmax(lo.xyz - po, po - hi.xyz), (float3)(0.0f));
    const float gap2 = dot(gap, gap);
    if (gap2 > support2) {  // beyond the profile's support: R^_d = 0 for every vertex inside
      nd = info.x;
      continue;
    }
    const float3 np = node_pos[nd].xyz;
    const float3 dn = po - np;
    if (gap2 > 0.0f && lo.w < eps * dot(dn, dn)) {  // used whole
#if MODE != 1
      const float3 w = pair_rd(vmat[info.w], plane_offset(vt[info.w].xyz, vb[info.w].xyz, dn, inv_pitch), mo,
                               plane_offset(to, bo, -dn, inv_pitch), MATERIAL_PASS);
#endif
#if MODE == 0
      acc += w * vsrc[n + nd].xyz;
#elif MODE == 2
      out_entries[slot++] = (uint4)(as_uint(w.x), as_uint(w.y), as_uint(w.z), (uint)(n + nd));
#endif
      ++count;
      nd = info.x;
      continue;
    }
    if (info.z > 0) {  // leaf: every vertex inside the support on its own
      for (int j = info.y; j < info.y + info.z; ++j) {
        const float3 pj = vpos[j].xyz;
        const float3 dj = po - pj;
        if (dot(dj, dj) > support2) continue;
#if MODE != 1
        const float3 w = pair_rd(vmat[j], plane_offset(vt[j].xyz, vb[j].xyz, dj, inv_pitch), mo,
                                 plane_offset(to, bo, -dj, inv_pitch), MATERIAL_PASS);
#endif
#if MODE == 0
        acc += w * vsrc[j].xyz;
#elif MODE == 2
        out_entries[slot++] = (uint4)(as_uint(w.x), as_uint(w.y), as_uint(w.z), (uint)j);
#endif
        ++count;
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
__kernel void apply_cut(const int n, __global const int* restrict offsets, __global const uint4* restrict entries,
                        __global const float4* restrict vsrc, __global float4* restrict out_m) {
  const int o = get_global_id(0);
  if (o >= n) return;
  float3 acc = (float3)(0.0f);
  const int end = offsets[o + 1];
  for (int e = offsets[o]; e < end; ++e) {
    const uint4 w = entries[e];  // weight bits R G B, source index (integers: no float op touches them)
    acc = fma(as_float3(w.xyz), vsrc[w.w].xyz, acc);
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
