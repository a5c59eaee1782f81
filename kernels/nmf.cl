// Windowed NMF of the anisotropic residual (paper §III-C, eq. 2-3) on the valid-window mask Omega:
// the multiplicative update of F or H (one kernel, both directions) with the objective fused,
// and the reconstruction FH. Host routine: src/fit/nmf_solver.cpp; double CPU references:
// src/fit/nmf_reference.cpp; layout: src/fit/nmf_layout.hpp.
//
// Defines: TV (term vector width, 4 or 8) and NV (vectors per factor row; T is padded to
// TP = NV TV terms that stay 0). One work-item owns one point: its row of F (or column of H)
// lives in NV registers, FH(i, k) is NV FMAs plus a horizontal sum, and each numerator /
// denominator update is a vector FMA with a row loaded once and used twice. Window entries go
// 8 at a time, so the divisions, the log and the data loads are float8.
//
// Data, point-major [p][K8] (K8 = window rounded up to 8, padding marked): the symmetrised
// profile P (-1 where the exit is outside the sample), and the isotropic term G(x, x+d) = P_x(|d|)
// of eq. 2, from the point's knots iso [p][S] and the hat weights of each offset (hat[k] = w0, w1,
// knot s). The fit target and its weight are formed on the fly:
//   Omega = {P >= 0, G > 0},  q = max(P / G - c_sparse, eps),  w = G (G-weighted KL) or 1 (residual).
// Update of F at entry point i: own row F_i, neighbour rows H_{i+d_k}, data P(i,k), G from i's knots.
// Update of H at exit point j: the entries (i, k) with i + d_k = j are, by the symmetry of P,
// P(i, k) = P(j, mirror k) with i = j + d_{mirror k}: j's own row of P, neighbour rows F_i, and
// Gt(j, k') = G(j + d_k', mirror k'), an exit-major array (the knots of i would be a gather).
// Same loop for both, no atomics.
// F and H: point-major [p][TP] on a grid of Wp = W + 2R columns with a zero border (`top` rows
// above the sample, more below), so x + d is always in bounds, also for the 8-entry chunks that
// run past a window's first or last row; off[k] is d_k on that grid, for k past the window too.
// P and G have `guard` floats before the first point and after the last, for the blocked loads.
// Objective (both losses): D = sum_Omega w (FH - q + q log(q / FH)), a weighted generalized KL.
// Reductions: per-group tree in local memory, group partials summed on the host in double:
// deterministic, and PoCL has no float atomics.

#if !defined(TV) || !defined(NV) || !defined(S)
#error "TV (term vector width), NV (vectors per row) and S (radial knots) must be defined"
#endif
#define TP (TV * NV)

#define CAT_(a, b) a##b
#define CAT(a, b) CAT_(a, b)
typedef CAT(float, TV) floatt;
#define VLOADT CAT(vload, TV)
#define VSTORET CAT(vstore, TV)
#define UNROLL _Pragma("unroll")

#ifndef PY
#define PY 2  // points per work-item of nmf_update (register blocking along y)
#endif

#define NMF_EPS 1e-16f   // §III-C: eps = 1e-16 in max(P - c, eps) and in the division by FH
#define NMF_TINY 1e-30f  // keeps log() finite where q = 0 (off Omega, where w = 0 anyway)

static inline float hsum8(float8 v) {
  const float4 a = v.lo + v.hi;
  const float2 b = a.lo + a.hi;
  return b.x + b.y;
}

// x . y over the NV vectors of a padded row, before the horizontal sum.
static inline floatt dot_row(const floatt* x, __global const float* y) {
  floatt s = x[0] * VLOADT(0, y);
  UNROLL for (int v = 1; v < NV; ++v) s = fma(x[v], VLOADT(v, y), s);
  return s;
}

// Horizontal sums of 8 vectors into one float8, as a pairwise tree.
#if TV == 8
static inline float8 hsum8x8(const float8* s) {
  float8 a[4], b[2];
  UNROLL for (int n = 0; n < 4; ++n) a[n] = (float8)(s[2 * n].even, s[2 * n + 1].even) + (float8)(s[2 * n].odd, s[2 * n + 1].odd);
  UNROLL for (int n = 0; n < 2; ++n) b[n] = (float8)(a[2 * n].even, a[2 * n + 1].even) + (float8)(a[2 * n].odd, a[2 * n + 1].odd);
  return (float8)(b[0].even, b[1].even) + (float8)(b[0].odd, b[1].odd);
}
#else
static inline float8 hsum8x8(const float4* s) {
  float4 a[4], b[2];
  UNROLL for (int n = 0; n < 4; ++n) a[n] = (float4)(s[2 * n].even, s[2 * n + 1].even) + (float4)(s[2 * n].odd, s[2 * n + 1].odd);
  UNROLL for (int n = 0; n < 2; ++n) b[n] = (float4)(a[2 * n].even, a[2 * n + 1].even) + (float4)(a[2 * n].odd, a[2 * n + 1].odd);
  return (float8)(b[0], b[1]);
}
#endif

// Deterministic tree reduction of one value per work-item; work-group size must be a power of 2.
static void group_sum(float v, __local float* scratch, __global float* partial) {
  const int lid = get_local_id(1) * get_local_size(0) + get_local_id(0);
  const int n = get_local_size(0) * get_local_size(1);
  scratch[lid] = v;
  barrier(CLK_LOCAL_MEM_FENCE);
  for (int s = n / 2; s > 0; s >>= 1) {
    if (lid < s) scratch[lid] += scratch[lid + s];
    barrier(CLK_LOCAL_MEM_FENCE);
  }
  if (lid == 0) partial[get_group_id(1) * get_num_groups(0) + get_group_id(0)] = scratch[0];
}

// q and w of eq. 2 for 8 entries (0 off Omega, and off the window where `lane_ok` is false).
#define TARGET(p, g, lane_ok)                                                            \
  const int8 in = (p >= 0.0f) & (g > 0.0f) & (lane_ok);                                  \
  const float8 q = select((float8)(0.0f), fmax(p / g - c_sparse, NMF_EPS), in);          \
  const float8 w = select((float8)(0.0f), weighted ? g : (float8)(1.0f), in);

// G_x(r_k) = w0 v[s] + w1 v[s+1] for the 8 entries k.. of the point with knots v.
static inline float8 iso8(__global const float* v, __global const float4* h) {
  float g[8];
  UNROLL for (int e = 0; e < 8; ++e) {
    const float4 w = h[e];
    const int s = (int)w.z;
    g[e] = w.x * v[s] + w.y * v[s + 1];
  }
  return vload8(0, g);
}

// G is either the exit-major array Gt (g_from_knots = 0) or unused (1: from iso and hat, whose
// table has `guard` zero entries before k = 0 for the blocked points' chunks).
#define COMMON_ARGS                                                                                  \
  __global const float* restrict P, __global const float* restrict G, __global const float* restrict iso, \
      __global const float4* restrict hat, __global const int* restrict off, const int W, const int Hh,   \
      const int R, const int Wp, const int top, const int K8, const int guard, const float c_sparse,    \
      const int weighted, const int g_from_knots

// Multiplicative KL update (Lee & Seung, with weights w) of the rows X of one factor against the
// rows Y of the other:   X[p][t] <- X[p][t] * sum_k Y[p+d_k][t] w q / FH  /  sum_k Y[p+d_k][t] w
// F update: X = F, Y = H, G = G.  H update: X = H, Y = F, G = Gt (see the header).
// A work-item owns PY points of a column, (x, y0 .. y0+PY-1): the exit of point p at entry k - p
// side is the exit of point 0 at entry k, so each loaded row of Y serves all PY points (register
// blocking). Loop index k counts exits in point 0's frame, rows -R .. R+PY-1.
// omega > 1 over-relaxes the step, X <- X (num / den)^omega (the host checks that D still falls).
// A term with no weight keeps its value. With with_objective, the objective D of the factors it
// reads is reduced into `partial` (one value per work-group).
__kernel void nmf_update(COMMON_ARGS, __global float* restrict X, __global const float* restrict Y,
                         const int with_objective, const float omega, __global float* restrict partial,
                         __local float* scratch) {
  const int x = get_global_id(0), y0 = get_global_id(1) * PY;
  float obj = 0.0f;
  if (x < W && y0 < Hh) {
    const int side = 2 * R + 1, K = side * side, np = min(PY, Hh - y0);
    const int pt = (y0 + top) * Wp + x + R, base = guard + (y0 * W + x) * K8, pstride = W * K8;
    floatt xr[PY][NV], num[PY][NV], den[PY][NV];
    UNROLL for (int p = 0; p < PY; ++p) UNROLL for (int v = 0; v < NV; ++v) {
      xr[p][v] = p < np ? VLOADT(v, X + (pt + p * Wp) * TP) : (floatt)(0.0f);
      num[p][v] = (floatt)(0.0f);
      den[p][v] = (floatt)(0.0f);
    }
    const int kb = ((max(-R, -y0) + R) * side) & ~7;
    const int ke = (min(R + np - 1, Hh - 1 - y0) + R + 1) * side;
    float8 acc = (float8)(0.0f);
    for (int k = kb; k < ke; k += 8) {
      floatt dots[PY][8];
      UNROLL for (int e = 0; e < 8; ++e) {
        __global const float* yp = Y + (pt + off[k + e]) * TP;
        UNROLL for (int v = 0; v < NV; ++v) {
          const floatt yv = VLOADT(v, yp);
          UNROLL for (int p = 0; p < PY; ++p) dots[p][e] = v == 0 ? xr[p][0] * yv : fma(xr[p][v], yv, dots[p][e]);
        }
      }
      float wr[PY][8], we[PY][8];
      UNROLL for (int p = 0; p < PY; ++p) {
        const int kp = k - p * side;  // this chunk in point p's own window
        const int pp = p < np ? p : 0;  // a missing point reads point 0 (masked below)
        const int row = base + pp * pstride + kp;
        const float8 pv = vload8(0, P + row);
        const float8 gv = g_from_knots ? iso8(iso + ((y0 + pp) * W + x) * S, hat + guard + kp) : vload8(0, G + row);
        const int8 lane = (int8)(0, 1, 2, 3, 4, 5, 6, 7) + kp;
        TARGET(pv, gv, (lane >= 0) & (lane < K) & (int8)(p < np ? -1 : 0))  // vector truth is -1
        const float8 fh = hsum8x8(dots[p]);
        const float8 ratio = q / (fh + NMF_EPS);
        // The log costs a third of the time: the host asks for D only every few iterations.
        if (with_objective) acc += w * (fh - q + q * log(fmax(ratio, NMF_TINY)));
        vstore8(w * ratio, 0, wr[p]);
        vstore8(w, 0, we[p]);
      }
      UNROLL for (int e = 0; e < 8; ++e) {
        __global const float* yp = Y + (pt + off[k + e]) * TP;
        UNROLL for (int v = 0; v < NV; ++v) {
          const floatt yv = VLOADT(v, yp);
          UNROLL for (int p = 0; p < PY; ++p) {
            num[p][v] = fma((floatt)(wr[p][e]), yv, num[p][v]);
            den[p][v] = fma((floatt)(we[p][e]), yv, den[p][v]);
          }
        }
      }
    }
    UNROLL for (int p = 0; p < PY; ++p)
      if (p < np)
        UNROLL for (int v = 0; v < NV; ++v)
          VSTORET(select(xr[p][v], xr[p][v] * (omega == 1.0f ? num[p][v] / den[p][v] : pow(num[p][v] / den[p][v], (floatt)(omega))),
                         den[p][v] > 0.0f),
                  v, X + (pt + p * Wp) * TP);
    obj = hsum8(acc);
  }
  group_sum(obj, scratch, partial);
}

// The objective D of eq. 2 for the current F (X) and H (Y); with write_fh, fh_out [p][K8] gets
// FH on Omega and 0 elsewhere.
__kernel void nmf_objective(COMMON_ARGS, __global const float* restrict X, __global const float* restrict Y,
                            __global float* restrict fh_out, const int write_fh, __global float* restrict partial,
                            __local float* scratch) {
  const int x = get_global_id(0), y = get_global_id(1);
  float obj = 0.0f;
  if (x < W && y < Hh) {
    const int pt = (y + top) * Wp + x + R, base = guard + (y * W + x) * K8, side = 2 * R + 1;
    floatt xr[NV];
    UNROLL for (int v = 0; v < NV; ++v) xr[v] = VLOADT(v, X + pt * TP);
    const int kb = ((max(-R, -y) + R) * side) & ~7;
    const int ke = (min(R, Hh - 1 - y) + R + 1) * side;
    float8 acc = (float8)(0.0f);
    for (int k = kb; k < ke; k += 8) {
      floatt dots[8];
      UNROLL for (int e = 0; e < 8; ++e) dots[e] = dot_row(xr, Y + (pt + off[k + e]) * TP);
      const float8 fh = hsum8x8(dots), pv = vload8(0, P + base + k);
      const float8 gv = g_from_knots ? iso8(iso + (y * W + x) * S, hat + guard + k) : vload8(0, G + base + k);
      TARGET(pv, gv, (int8)(-1))
      acc += w * (fh - q + q * log(fmax(q / (fh + NMF_EPS), NMF_TINY)));
      if (write_fh) vstore8(select((float8)(0.0f), fh, w > 0.0f), 0, fh_out + base + k);
    }
    obj = hsum8(acc);
  }
  group_sum(obj, scratch, partial);
}
