// Windowed NMF of the anisotropic residual (paper §III-C, eq. 2-3) on the valid-window mask Omega:
// one kernel for the multiplicative update of F or of H, the objective and the reconstruction FH.
// Host routine: src/fit/nmf_solver.cpp; double CPU references: src/fit/nmf_reference.cpp; layout:
// src/fit/nmf_layout.hpp; the roofline of one iteration and the measured variants: docs/fitting.md.
//
// A work-item owns VW neighbouring points of a row (lanes = points, so no horizontal sums): its
// rows of X (F or H) live in TERMS registers, and for each window offset d it loads the VW rows
// of the other factor Y at the exits x + d (one vector per term, contiguous on the term-major
// grid), the VW data values of the offset (its own contiguous block of P), and forms
//   Omega = {P >= 0 (exit in the sample), G > 0},  q = max(P / G - c_sparse, eps),
//   w = G (G-weighted KL) or 1 (the residual rule),   FH = sum_t X_t Y_t(x + d),
// with G = G_x(|d|) (eq. 2) from the knots of the entry point. Accumulating over the window:
//   num_t += w q / FH * Y_t(x + d),  den_t += w Y_t(x + d);   X_t <- X_t (num_t / den_t)^omega.
// F update at entry point i: X = F, Y = H, P(i, d), G from i's knots (g_at_exit = 0).
// H update at exit point j: the entries (i, k) with i + d_k = j are, by the symmetry of P,
// P(i, k) = P(j, -d_k) with i = j + d: j's own block of P, Y = F at j + d, and G from the knots
// of the entry point j + d (g_at_exit = 1). Same loop for both, no gathers, no atomics.
// Objective (both losses): D = sum_Omega w (FH - q + q log(q / FH)), a weighted generalised KL,
// reduced per group in local memory; the host adds the group sums in double.
//
// Two loop shapes (ROWPASS, chosen by the host from the device):
// ROWPASS = 0 (GPUs): one pass per offset, FH then the 2T sums, the T neighbour values read twice.
// ROWPASS = 1 (CPUs): a work-item owns RB point rows (-DRB, 2 on CPUs) of VW points. For every row
//   of the other factor Y within the window of one of them (row y0 + r sees Y row yy at
//   dy = yy - y0 - r), pass A forms FH of every offset of the RB rows in blocks of TA terms (-DTA:
//   RB TA rows of X in registers), each load of Y feeding RB FMAs, into a private array (L1). A
//   lean loop per row then forms the coefficients w q / FH and w (G from the knots, P, the mask,
//   one divide) beside them, prefetching the next window row of P; the common case (no objective,
//   no FH output, G-weighted loss) has its own copy with those flags as constants, which halved
//   the loop's instructions (docs/fitting.md, round 5). Pass B walks the Y row once per block of
//   TB terms with 2 RB TB sums in registers (each load of Y feeds 2 RB FMAs; the sums of all terms
//   live in memory between blocks). Every register set fits the 32 vector registers of AVX-512, where the one-pass
//   loop needs 3T (docs/fitting.md: roofline, and the measured variants).
#include "nmf_common.h"

#ifndef ROWPASS
#define ROWPASS 0
#endif
#define ALWAYS_INLINE static inline __attribute__((always_inline))

// The reciprocal of d > 0 to float precision without a divide instruction (a divide stalls the
// FMA port for ~8 cycles on AVX-512 cores): Newton steps from an exponent-flip first guess,
// relative error 5% -> 2.6e-3 -> 6.6e-6 -> 1.5e-7 (rounding). For normal d > 0 (d >= NMF_EPS here).
static inline floatv recip(const floatv d) {
#if RECIP_NEWTON
  floatv r = as_floatv((intv)(0x7EF311C3) - as_intv(d));
  r = r * fma(-d, r, (floatv)(2.0f));
  r = r * fma(-d, r, (floatv)(2.0f));
  r = r * fma(-d, r, (floatv)(2.0f));
  return r;
#else
  return (floatv)(1.0f) / d;
#endif
}

#if ROWPASS
#ifndef RB
#define RB 1
#endif
#ifndef TA
#define TA TERMS
#endif
#define NOFF (2 * WIN_R + 1)
// A software prefetch where the compiler has one (clang, so PoCL): a hint, never a fault.
#if defined(__clang__)
#define PREFETCH(p) __builtin_prefetch(p)
#else
#define PREFETCH(p)
#endif

// Pass A of one block of `nt` terms (from term tb): the partial FH of the RB rows at every offset of
// the Y row at nrow (the first block starts from 0). One load of Y feeds the RB rows' FMAs.
ALWAYS_INLINE void fh_block(const int tb, const int nt, const int first, __global const float* restrict X,
                            __global const float* restrict Y, const int* own, const int nrow, const int dx0,
                            const int dx1, floatv (*fh)[NOFF]) {
  floatv xr[RB][TA];
  UNROLL_T for (int r = 0; r < RB; ++r) UNROLL_T for (int t = 0; t < nt; ++t) xr[r][t] =
      LOADV(X + (tb + t) * GPLANE + own[r]);
  const __global float* yp = Y + nrow + tb * GPLANE;
  for (int dx = dx0; dx <= dx1; ++dx) {
    floatv a[RB];
    UNROLL_T for (int r = 0; r < RB; ++r) a[r] = first ? (floatv)(0.0f) : fh[r][dx + WIN_R];
    UNROLL_T for (int t = 0; t < nt; ++t) {
      const floatv yv = LOADV(yp + dx + t * GPLANE);
      UNROLL_T for (int r = 0; r < RB; ++r) a[r] = fma(xr[r][t], yv, a[r]);
    }
    UNROLL_T for (int r = 0; r < RB; ++r) fh[r][dx + WIN_R] = a[r];
  }
}

// Pass B of one block of `nt` terms: the 2 RB nt sums in registers over the row's offsets (the
// sums of all terms live in memory between blocks). One load of Y feeds 2 RB FMAs.
ALWAYS_INLINE void sum_block(const int tb, const int nt, __global const float* restrict Y2, const int nrow,
                             const int dx0, const int dx1, floatv (*ratio)[NOFF], floatv (*wm)[NOFF],
                             floatv (*num)[TERMS], floatv (*den)[TERMS]) {
  floatv n[RB][TB], d[RB][TB];
  UNROLL_T for (int r = 0; r < RB; ++r) UNROLL_T for (int t = 0; t < nt; ++t) {
    n[r][t] = num[r][tb + t];
    d[r][t] = den[r][tb + t];
  }
  const __global float* yq = Y2 + nrow + tb * GPLANE;
  for (int dx = dx0; dx <= dx1; ++dx) {
    floatv c[RB], v[RB];
    UNROLL_T for (int r = 0; r < RB; ++r) {
      c[r] = ratio[r][dx + WIN_R];
      v[r] = wm[r][dx + WIN_R];
    }
    UNROLL_T for (int t = 0; t < nt; ++t) {
      const floatv yv = LOADV(yq + dx + t * GPLANE);
      UNROLL_T for (int r = 0; r < RB; ++r) {
        n[r][t] = fma(c[r], yv, n[r][t]);
        d[r][t] = fma(v[r], yv, d[r][t]);
      }
    }
  }
  UNROLL_T for (int r = 0; r < RB; ++r) UNROLL_T for (int t = 0; t < nt; ++t) {
    num[r][tb + t] = n[r][t];
    den[r][tb + t] = d[r][t];
  }
}
// Zero coefficients for n offsets of a row that does not see the current Y row.
ALWAYS_INLINE void zero_row(floatv* rr, floatv* wr, const int n) {
  for (int i = 0; i < n; ++i) rr[i] = wr[i] = (floatv)(0.0f);
}

// The coefficients w q / FH and w of n consecutive offsets of one point row (fr: their FH) into
// rr and wr, with the objective's terms added to *acc: P, the hat table and the knots walked by
// pointers (the knots move with the offset in the H update, kstep = 1). Called with constant flags
// for the common case, so that copy has no branches and no objective code.
ALWAYS_INLINE void coef_row(const __global float* pp, const __global float4* hp, const __global float* kb,
                            const int kstep, const floatv* fr, floatv* rr, floatv* wr, const int n, const int EB,
                            const int ahead, const float c_sparse, const int weighted, const int with_objective,
                            const int write_fh, __global float* fh_out, const __global float* P, floatv* acc) {
  for (int i = 0; i < n; ++i) {
    const float4 h = hp[i];
    const __global float* v = kb + as_int(h.w);
    kb += kstep;
    const floatv g = h.x * LOADV(v) + h.y * LOADV(v + GPLANE);
    const floatv p = LOADV(pp);
    // The same offset of the next window row: P streams from memory, and the hardware
    // prefetcher alone leaves this loop waiting for it (docs/fitting.md).
    PREFETCH(pp + ahead);
    // P < 0 marks exits outside the sample (and lanes past W): Omega needs no index tests.
    const intv in = (p >= 0.0f) & (g > 0.0f);
    const floatv f = fr[i];
    // w q without a division for the G-weighted loss: G max(P / G - c, eps) = max(P - c G, eps G).
    // max, not fmax (whose NaN rules cost three instructions more per entry vector): the operands
    // are finite wherever they count. P and the knots are (the readers refuse NaN and Inf); NaN or
    // Inf arise only from P / G in lanes with G == 0, outside Omega, which the select discards.
    const floatv wq = weighted ? max(p - c_sparse * g, NMF_EPS * g) : max(p / g - c_sparse, (floatv)(NMF_EPS));
    const floatv w = weighted ? g : (floatv)(1.0f);
    const floatv rf = recip(f + NMF_EPS);
    rr[i] = select((floatv)(0.0f), wq * rf, in);
    wr[i] = select((floatv)(0.0f), w, in);
    // The log costs as much as the FMAs of a few terms: the host asks for D every few iterations.
    if (with_objective) {
      const floatv q = wq / w;
      *acc += select((floatv)(0.0f), w * f - wq + wq * log(fmax(q * rf, NMF_TINY)), in);
    }
    if (write_fh) STOREV(select((floatv)(0.0f), f, in), fh_out + (pp - P));
    pp += EB;
  }
}
#endif

// X_t <- X_t (num_t / den_t)^omega at one vector of points. A term without weight keeps its
// value (also the border lanes past W, which stay 0); values below FLOOR become 0, so the factors
// never hold subnormal floats.
ALWAYS_INLINE void update_x(__global float* x, const floatv num, const floatv den, const float omega) {
  const floatv xv = LOADV(x);
  const floatv r = num / den;
  floatv nx = xv * step_pow(r, omega);
  nx = select(xv, nx, den > 0.0f);
  nx = select(nx, (floatv)(0.0f), nx < FLOOR);
  STOREV(nx, x);
}

// mode: 1 = update X (with_objective: D of the factors read, reduced into `partial`);
//       0 = objective only (write_fh: FH on Omega, 0 elsewhere, into fh_out).
// Y2 is the same buffer as Y (the one-pass loop reads the T neighbour rows a second time through
// it, so that the compiler does not keep T rows live in registers across the division).
__kernel void nmf_update(__global const float* restrict P, __global const float* restrict knots,
                         __global const float4* restrict hat, __global float* restrict X,
                         __global const float* restrict Y, __global const float* restrict Y2, GEOMETRY_ARGS,
                         const float c_sparse, const int weighted, const int g_at_exit, const int mode,
                         const int with_objective, const float omega, __global float* restrict fh_out,
                         const int write_fh, __global float* restrict partial, __local float* scratch) {
  const int x0 = get_global_id(0) * VW;
  float obj = 0.0f;
#if ROWPASS
  const int y0 = get_global_id(1) * RB;
  if (x0 < W && y0 < Hh) {
    const int side = 2 * R + 1;
    const int K = side * side;
    const int nr = min(RB, Hh - y0);  // rows of this work-item (fewer in the last block of rows)
    const int dx0 = max(-R, -(x0 + VW - 1)), dx1 = min(R, W - 1 - x0);
    // Rows past Hh (nr < RB) read the last row's data and are never active or written.
    int own[RB], blk[RB];
    UNROLL_T for (int r = 0; r < RB; ++r) {
      const int yr = min(y0 + r, Hh - 1);
      own[r] = (yr + top) * Wp + x0 + left;
      blk[r] = (yr * (Wv / EB) + x0 / EB) * K * EB + x0 % EB;
    }
    floatv acc = (floatv)(0.0f);
    // Sums of all T terms of the RB rows, in memory between the term blocks.
    floatv num[RB][TERMS], den[RB][TERMS];
    for (int r = 0; r < RB; ++r)
      for (int t = 0; t < TERMS; ++t) num[r][t] = den[r][t] = (floatv)(0.0f);
    // Every Y row within the window of one of the rows: row y0 + r sees it at dy = yy - y0 - r.
    const int yy0 = max(0, y0 - R), yy1 = min(Hh - 1, y0 + nr - 1 + R);
    for (int yy = yy0; yy <= yy1; ++yy) {
      const int nrow = (yy + top) * Wp + x0 + left;
      floatv fh[RB][NOFF], ratio[RB][NOFF], wm[RB][NOFF];
      int krow[RB], act[RB];
      UNROLL_T for (int r = 0; r < RB; ++r) {
        const int dy = yy - y0 - r;
        act[r] = r < nr && dy >= -R && dy <= R;
        krow[r] = (clamp(dy, -R, R) + R) * side + R;
      }
      // Pass A: FH of every offset for the RB rows, TA terms of X in registers at a time.
      {
        // The first block starts the sums from 0 (its own copy: no test per offset).
        int tb = min(TA, TERMS);
        fh_block(0, tb, 1, X, Y, own, nrow, dx0, dx1, fh);
#pragma nounroll
        for (; tb + TA <= TERMS; tb += TA) fh_block(tb, TA, 0, X, Y, own, nrow, dx0, dx1, fh);
#if TERMS > TA && TERMS % TA
        fh_block(tb, TERMS % TA, 0, X, Y, own, nrow, dx0, dx1, fh);
#endif
      }
      // The coefficients w q / FH and w of each row's offsets (0 where the row does not see this
      // Y row), one lean loop per row; the loop without the objective is the common case (the host
      // asks for D every few iterations) and gets its own copy with the flags as constants.
      UNROLL_T for (int r = 0; r < RB; ++r) {
        const int k0 = krow[r] + dx0;
        const __global float* kb = knots + (g_at_exit ? nrow + dx0 : own[r]);
        if (!act[r])
          zero_row(ratio[r] + WIN_R + dx0, wm[r] + WIN_R + dx0, dx1 - dx0 + 1);
        else if (weighted && !with_objective && !write_fh)
          coef_row(P + blk[r] + k0 * EB, hat + k0, kb, g_at_exit, fh[r] + WIN_R + dx0, ratio[r] + WIN_R + dx0,
                   wm[r] + WIN_R + dx0, dx1 - dx0 + 1, EB, side * EB, c_sparse, 1, 0, 0, fh_out, P, &acc);
        else
          coef_row(P + blk[r] + k0 * EB, hat + k0, kb, g_at_exit, fh[r] + WIN_R + dx0, ratio[r] + WIN_R + dx0,
                   wm[r] + WIN_R + dx0, dx1 - dx0 + 1, EB, side * EB, c_sparse, weighted, with_objective, write_fh,
                   fh_out, P, &acc);
      }
      // Pass B: the 2T sums of the RB rows, TB terms at a time.
      if (mode) {
        int tb = 0;
#pragma nounroll
        for (; tb + TB <= TERMS; tb += TB) sum_block(tb, TB, Y2, nrow, dx0, dx1, ratio, wm, num, den);
#if TERMS % TB
        sum_block(tb, TERMS % TB, Y2, nrow, dx0, dx1, ratio, wm, num, den);
#endif
      }
    }
    if (mode)
      for (int r = 0; r < nr; ++r)
        UNROLL_T for (int t = 0; t < TERMS; ++t) update_x(X + t * GPLANE + own[r], num[r][t], den[r][t], omega);
    obj = hsumv(acc);
  }
#else
  const int y = get_global_id(1);
  if (x0 < W && y < Hh) {
    const int side = 2 * R + 1;
    const int K = side * side;
    const int own = (y + top) * Wp + x0 + left;
    const int blk = (y * (Wv / EB) + x0 / EB) * K * EB + x0 % EB;
    const int dy0 = max(-R, -y), dy1 = min(R, Hh - 1 - y);
    const int dx0 = max(-R, -(x0 + VW - 1)), dx1 = min(R, W - 1 - x0);
    floatv acc = (floatv)(0.0f);
    const intv xl = LANES + x0;
    const intv lane_in = xl < W;
    floatv xr[TERMS], num[TERMS], den[TERMS];
    UNROLL_T for (int t = 0; t < TERMS; ++t) {
      xr[t] = LOADV(X + t * GPLANE + own);
      num[t] = den[t] = (floatv)(0.0f);
    }
    for (int dy = dy0; dy <= dy1; ++dy) {
      const int krow = (dy + R) * side + R, nrow = own + dy * Wp;
      for (int dx = dx0; dx <= dx1; ++dx) {
        const int k = krow + dx, nb = nrow + dx;
        const floatv g = iso_value(knots + (g_at_exit ? nb : own), hat[k]);
        const intv in_g = lane_in & (xl + dx >= 0) & (xl + dx < W) & (g > 0.0f);
        const floatv p = LOADV(P + blk + k * EB);
        const intv in = in_g & (p >= 0.0f);
        const __global float* yp = Y + nb;
        // Two partial sums halve the latency of the dependent FMA chain.
        floatv fa = (floatv)(0.0f), fb = (floatv)(0.0f);
        UNROLL_T for (int t = 0; t + 1 < TERMS; t += 2) {
          fa = fma(xr[t], LOADV(yp + t * GPLANE), fa);
          fb = fma(xr[t + 1], LOADV(yp + (t + 1) * GPLANE), fb);
        }
        if (TERMS & 1) fa = fma(xr[TERMS - 1], LOADV(yp + (TERMS - 1) * GPLANE), fa);
        const floatv fh = fa + fb;
        const floatv wq = weighted ? fmax(p - c_sparse * g, NMF_EPS * g) : fmax(p / g - c_sparse, NMF_EPS);
        if (mode) {
          const floatv ratio = select((floatv)(0.0f), wq / (fh + NMF_EPS), in);
          const floatv wm = select((floatv)(0.0f), weighted ? g : (floatv)(1.0f), in);
          const __global float* yq = Y2 + nb;
          UNROLL_T for (int t = 0; t < TERMS; ++t) {
            const floatv yv = LOADV(yq + t * GPLANE);
            num[t] = fma(ratio, yv, num[t]);
            den[t] = fma(wm, yv, den[t]);
          }
        }
        if (with_objective) {
          const floatv w = weighted ? g : (floatv)(1.0f);
          const floatv q = wq / w;
          acc += select((floatv)(0.0f), w * fh - wq + wq * log(fmax(q / (fh + NMF_EPS), NMF_TINY)), in);
        }
        if (write_fh) STOREV(select((floatv)(0.0f), fh, in), fh_out + blk + k * EB);
      }
    }
    if (mode)
      UNROLL_T for (int t = 0; t < TERMS; ++t) update_x(X + t * GPLANE + own, num[t], den[t], omega);
    obj = hsumv(acc);
  }
#endif
  group_sum(obj, scratch, partial);
}
