// Windowed NMF of the anisotropic residual (paper §III-C, eq. 2-3) on the valid-window mask Omega:
// reconstruction FH, objective partial sums, and the multiplicative H and F updates. Host routine:
// src/fit/nmf_solver.cpp; double CPU references: src/fit/nmf_reference.cpp; layout: src/fit/nmf_layout.hpp.
//
// Defines: T (terms), VW (points per work-item, 4/8/16: one work-item owns VW consecutive points of
// a row, so every load is a contiguous VW-vector and PoCL emits plain vector code).
// Data per window entry (i, k), in planes [k][y][x] (row stride Wv, a guard of `guard` floats
// before plane 0): q = max(P/G - c_sparse, eps), the fit target, and w, its weight (G for the
// G-weighted KL, 1 for the residual KL, 0 off Omega). F and H live on a zero-padded grid of
// Wp x Hp per term (R pixels of padding), so x +- d is always in bounds.
// Objective (both losses): D = sum_Omega w (FH - q + q log(q / FH)), a weighted generalized KL.
// Reductions: per-group tree in local memory, group partials summed on the host in double:
// deterministic, and PoCL has no float atomics.

#ifndef T
#error "T (number of NMF terms) must be defined"
#endif
#ifndef VW
#define VW 8
#endif

#define CAT_(a, b) a##b
#define CAT(a, b) CAT_(a, b)
typedef CAT(float, VW) floatv;
typedef CAT(int, VW) intv;
#define VLOAD CAT(vload, VW)
#define VSTORE CAT(vstore, VW)

#if VW == 4
#define LANES ((intv)(0, 1, 2, 3))
#elif VW == 8
#define LANES ((intv)(0, 1, 2, 3, 4, 5, 6, 7))
#elif VW == 16
#define LANES ((intv)(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15))
#else
#error "VW must be 4, 8 or 16"
#endif

#define NMF_EPS 1e-16f   // §III-C: eps = 1e-16 guards the division by FH
#define NMF_TINY 1e-30f  // keeps log() finite where q = 0 (off Omega, where w = 0 anyway)

// Geometry shared by every kernel (mirrors NmfLayout in src/fit/nmf_layout.hpp).
#define GEOMETRY_ARGS                                                                              \
  const int W, const int Hh, const int R, const int Wv, const int Wp, const int fplane,          \
      const int eplane, const int guard

static inline float sum8(float8 v) {
  return ((v.s0 + v.s1) + (v.s2 + v.s3)) + ((v.s4 + v.s5) + (v.s6 + v.s7));
}
static inline float lane_sum(floatv v) {
#if VW == 4
  return (v.s0 + v.s1) + (v.s2 + v.s3);
#elif VW == 8
  return sum8(v);
#else
  return sum8(v.lo) + sum8(v.hi);
#endif
}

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

// (FH)(i, k) = sum_t F[i][t] H[t][i + d_k] for the VW points of one work-item, and the weighted KL
// term of eq. 2 on Omega. `fh_out` (may be 0) receives FH where w > 0, else 0.
__kernel void nmf_objective(__global const float* restrict q, __global const float* restrict w,
                            __global const float* restrict F, __global const float* restrict H,
                            GEOMETRY_ARGS, __global float* restrict fh_out, const int write_fh,
                            __global float* restrict partial, __local float* scratch) {
  const int bx = get_global_id(0), y = get_global_id(1);
  const int x0 = bx * VW, side = 2 * R + 1;
  float obj = 0.0f;
  if (x0 < W && y < Hh) {
    const int pc = (y + R) * Wp + x0 + R;
    floatv f[T];
    for (int t = 0; t < T; ++t) f[t] = VLOAD(0, F + t * fplane + pc);
    floatv acc = (floatv)(0.0f);
    const int dy0 = max(-R, -y), dy1 = min(R, Hh - 1 - y);
    for (int dy = dy0; dy <= dy1; ++dy) {
      for (int dx = -R; dx <= R; ++dx) {
        const int e = guard + ((dy + R) * side + dx + R) * eplane + y * Wv + x0;
        const floatv qv = VLOAD(0, q + e), wv = VLOAD(0, w + e);
        const int pj = pc + dy * Wp + dx;
        floatv fh = (floatv)(0.0f);
        for (int t = 0; t < T; ++t) fh = fma(f[t], VLOAD(0, H + t * fplane + pj), fh);
        const floatv ratio = qv / (fh + NMF_EPS);
        acc += wv * (fh - qv + qv * log(fmax(ratio, NMF_TINY)));
        if (write_fh) VSTORE(select((floatv)(0.0f), fh, wv > 0.0f), 0, fh_out + e);
      }
    }
    obj = lane_sum(acc);
  }
  group_sum(obj, scratch, partial);
}

// H update for the VW exit points j of one work-item (Lee-Seung KL rule with weights w):
//   H[t][j] <- H[t][j] * sum_{(i,k): i + d_k = j} F[i][t] w q / FH  /  sum F[i][t] w
// The entries with exit j are i = j - d_k: the same window walked backwards, a gather, so no
// atomics. Lanes whose entry point falls outside the sample get w = 0 (their loads may read a
// neighbouring row or the guard, always finite data). A term with no weight keeps its value.
__kernel void nmf_update_h(__global const float* restrict q, __global const float* restrict w,
                           __global const float* restrict F, __global float* restrict H, GEOMETRY_ARGS) {
  const int bx = get_global_id(0), y = get_global_id(1);
  const int x0 = bx * VW, side = 2 * R + 1;
  if (x0 >= W || y >= Hh) return;
  const int pc = (y + R) * Wp + x0 + R;
  floatv h[T], num[T], den[T];
  for (int t = 0; t < T; ++t) {
    h[t] = VLOAD(0, H + t * fplane + pc);
    num[t] = (floatv)(0.0f);
    den[t] = (floatv)(0.0f);
  }
  // Entry points of this exit row: y_i = y - dy must lie in the sample.
  const int dy0 = max(-R, y - (Hh - 1)), dy1 = min(R, y);
  for (int dy = dy0; dy <= dy1; ++dy) {
    for (int dx = -R; dx <= R; ++dx) {
      const int xi = x0 - dx;
      if (xi + VW <= 0 || xi >= W) continue;
      const intv lane_x = LANES + xi;
      const int e = guard + ((dy + R) * side + dx + R) * eplane + (y - dy) * Wv + xi;
      const floatv qv = VLOAD(0, q + e);
      const floatv wv = select((floatv)(0.0f), VLOAD(0, w + e), (lane_x >= 0) & (lane_x < W));
      const int pi = pc - dy * Wp - dx;
      floatv fh = (floatv)(0.0f);
      for (int t = 0; t < T; ++t) fh = fma(VLOAD(0, F + t * fplane + pi), h[t], fh);
      const floatv wr = wv * qv / (fh + NMF_EPS);
      for (int t = 0; t < T; ++t) {
        const floatv fv = VLOAD(0, F + t * fplane + pi);
        num[t] = fma(wr, fv, num[t]);
        den[t] = fma(wv, fv, den[t]);
      }
    }
  }
  for (int t = 0; t < T; ++t)
    VSTORE(select(h[t], h[t] * num[t] / den[t], den[t] > 0.0f), 0, H + t * fplane + pc);
}

// F update for the VW entry points i of one work-item, fused with the objective of the factors it
// reads (F before, H after this iteration's H update), which is what the stopping test uses:
//   F[i][t] <- F[i][t] * sum_k H[t][i + d_k] w q / FH  /  sum_k H[t][i + d_k] w
// Lanes past the sample's right edge hold w = 0 and keep their F.
__kernel void nmf_update_f(__global const float* restrict q, __global const float* restrict w,
                           __global float* restrict F, __global const float* restrict H, GEOMETRY_ARGS,
                           __global float* restrict partial, __local float* scratch) {
  const int bx = get_global_id(0), y = get_global_id(1);
  const int x0 = bx * VW, side = 2 * R + 1;
  float obj = 0.0f;
  if (x0 < W && y < Hh) {
    const int pc = (y + R) * Wp + x0 + R;
    floatv f[T], num[T], den[T];
    for (int t = 0; t < T; ++t) {
      f[t] = VLOAD(0, F + t * fplane + pc);
      num[t] = (floatv)(0.0f);
      den[t] = (floatv)(0.0f);
    }
    floatv acc = (floatv)(0.0f);
    const int dy0 = max(-R, -y), dy1 = min(R, Hh - 1 - y);
    for (int dy = dy0; dy <= dy1; ++dy) {
      for (int dx = -R; dx <= R; ++dx) {
        if (x0 + dx + VW <= 0 || x0 + dx >= W) continue;  // every lane's exit is outside
        const int e = guard + ((dy + R) * side + dx + R) * eplane + y * Wv + x0;
        const floatv qv = VLOAD(0, q + e), wv = VLOAD(0, w + e);
        const int pj = pc + dy * Wp + dx;
        floatv fh = (floatv)(0.0f);
        for (int t = 0; t < T; ++t) fh = fma(f[t], VLOAD(0, H + t * fplane + pj), fh);
        const floatv ratio = qv / (fh + NMF_EPS);
        const floatv wr = wv * ratio;
        acc += wv * (fh - qv + qv * log(fmax(ratio, NMF_TINY)));
        for (int t = 0; t < T; ++t) {
          const floatv hv = VLOAD(0, H + t * fplane + pj);
          num[t] = fma(wr, hv, num[t]);
          den[t] = fma(wv, hv, den[t]);
        }
      }
    }
    for (int t = 0; t < T; ++t)
      VSTORE(select(f[t], f[t] * num[t] / den[t], den[t] > 0.0f), 0, F + t * fplane + pc);
    obj = lane_sum(acc);
  }
  group_sum(obj, scratch, partial);
}
