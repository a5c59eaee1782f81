// Reconstruction-aware refinement of G, F and H (src/fit/refine.cpp; docs/fitting.md): after the
// NMF, minimise the error of the reconstruction itself (eq. 3),
//   R^_e = sqrt(a_e a_e'),  a_e = P^_i(d) = G_i(|d|) F_i . H_{i+d},  e' = (i + d, -d) its partner,
// against the data by the weighted generalised KL divergence over the stored entries e = (i, d):
//   J = sum_e Om_e (R^_e - m_e + m_e log(m_e / R^_e)),  m_e = beta_e / Om_e,
// with beta_e = (w_i R_d(i, i+d) + w_o R_d(i+d, i)) / 2 and Om_e = (w_i + w_o) / 2 for point weights
// w (1 / energy of the point's window: the Table-I normalisation). beta and Om are symmetric in
// the pair, so each update reads its own block of beta, like P in kernels/nmf.cl.
// Majorising sqrt(a a') <= (c a + a' / c) / 2 with c = sqrt(a'_0 / a_0) at the current point and
// -log by Jensen makes each block update (F, H, the knots of G) a closed-form multiplicative step
// that cannot increase J (an MM step):
//   X_t <- X_t sum beta_e Y_t / FH_e  /  sum Om_e c_e G_e Y_t         (F: X = F, Y = H; H: swapped)
//   v_s <- v_s sum beta_e hat_s / G_e  /  sum Om_e c_e FH_e hat_s      (knots v of G, hat weights)
// Reciprocity holds by the form of R^, non-negativity by the multiplicative steps. omega > 1 takes
// the over-relaxed step X (num / den)^omega (no guarantee: the host checks J and undoes it).
// X and the knots are read at neighbours too, so updates write to separate output buffers.
#include "nmf_common.h"

#if !defined(S) || !defined(KNOT_FLOOR)
#error "S (radial knots) and KNOT_FLOOR must be defined"
#endif

// mode 0: J only (X = F, Y = H); 1: update X into X_out; 2: update the knots into knots_out;
// 3: update F (X = F, Y = H, g_at_exit = 0) and J of the state read, in one pass
// (X = F, Y = H). g_at_exit as in nmf_update: 0 for F and the knots, 1 for H.
__kernel void nmf_refine(__global const float* restrict B, __global const float* restrict wpt,
                         __global const float* restrict knots, __global const float4* restrict hat,
                         __global const float* restrict X, __global const float* restrict Y,
                         __global float* restrict X_out, __global float* restrict knots_out, GEOMETRY_ARGS,
                         const int g_at_exit, const int mode, const float omega,
                         __global float* restrict partial, __local float* scratch) {
  const int x0 = get_global_id(0) * VW, y = get_global_id(1);
  float obj = 0.0f;
  if (x0 < W && y < Hh) {
    const int side = 2 * R + 1, K = side * side;
    const int own = (y + top) * Wp + x0 + left;
    const int blk = (y * (Wv / EB) + x0 / EB) * K * EB + x0 % EB;
    const intv xl = LANES + x0;
    const intv lane_in = xl < W;
    const int dy0 = max(-R, -y), dy1 = min(R, Hh - 1 - y);
    const int dx0 = max(-R, -(x0 + VW - 1)), dx1 = min(R, W - 1 - x0);
    const floatv w_own = LOADV(wpt + own);
    floatv num[TERMS], den[TERMS];
    floatv knum[S + 1], kden[S + 1];
    UNROLL_T for (int t = 0; t < TERMS; ++t) num[t] = den[t] = (floatv)(0.0f);
    for (int s = 0; s <= S; ++s) knum[s] = kden[s] = (floatv)(0.0f);
    floatv acc = (floatv)(0.0f);
    for (int dy = dy0; dy <= dy1; ++dy) {
      const int krow = (dy + R) * side + R, nrow = own + dy * Wp;
      for (int dx = dx0; dx <= dx1; ++dx) {
        const int k = krow + dx, nb = nrow + dx;
        const float4 h = hat[k];
        const floatv g = iso_value(knots + (g_at_exit ? nb : own), h);   // G of the entry updated
        const floatv gp = iso_value(knots + (g_at_exit ? own : nb), h);  // G of its partner
        floatv fh = (floatv)(0.0f), fp = (floatv)(0.0f);
        UNROLL_T for (int t = 0; t < TERMS; ++t) {
          fh = fma(LOADV(X + t * GPLANE + own), LOADV(Y + t * GPLANE + nb), fh);  // FH of the entry
          fp = fma(LOADV(Y + t * GPLANE + own), LOADV(X + t * GPLANE + nb), fp);  // FH of the partner
        }
        const floatv a = g * fh, ap = gp * fp;
        const intv in = lane_in & (xl + dx >= 0) & (xl + dx < W) & (a > 0.0f) & (ap > 0.0f);
        const floatv b = LOADV(B + blk + k * EB);
        const floatv om = 0.5f * (w_own + LOADV(wpt + nb));
        const floatv sa = sqrt(a), sap = sqrt(ap);  // R^ = sa sap: no underflow of a a'
        const floatv c = sap / sa;
        if (mode & 1) {
          const floatv ratio = select((floatv)(0.0f), b / fh, in);
          const floatv wm = select((floatv)(0.0f), om * c * g, in);
          UNROLL_T for (int t = 0; t < TERMS; ++t) {
            const floatv yv = LOADV(Y + t * GPLANE + nb);
            num[t] = fma(ratio, yv, num[t]);
            den[t] = fma(wm, yv, den[t]);
          }
        } else if (mode == 2) {
          const int s = (int)h.z;
          const floatv rn = select((floatv)(0.0f), b / g, in), rd = select((floatv)(0.0f), om * c * fh, in);
          knum[s] = fma(rn, (floatv)(h.x), knum[s]);
          kden[s] = fma(rd, (floatv)(h.x), kden[s]);
          knum[s + 1] = fma(rn, (floatv)(h.y), knum[s + 1]);
          kden[s + 1] = fma(rd, (floatv)(h.y), kden[s + 1]);
        }
        if (mode == 0 || mode == 3) {
          const floatv r = sa * sap, m = b / om;
          acc += select((floatv)(0.0f), om * (r - m) + b * log(fmax(m, NMF_TINY) / r), in);
        }
      }
    }
    if (mode & 1)
      UNROLL_T for (int t = 0; t < TERMS; ++t) {
        const floatv xv = LOADV(X + t * GPLANE + own);
        const floatv r = num[t] / den[t];
        floatv nx = select(xv, xv * step_pow(r, omega), den[t] > 0.0f);
        nx = select(nx, (floatv)(0.0f), nx < FLOOR);
        STOREV(nx, X_out + t * GPLANE + own);
      }
    if (mode == 2) {
      // Knots below KNOT_FLOOR of the point's largest become 0, as after the isotropic fit
      // (src/fit/profile.hpp): a vanishing G would only blow up beta / G.
      floatv v[S];
      floatv vmax = (floatv)(0.0f);
      for (int s = 0; s < S; ++s) {
        const floatv v0 = LOADV(knots + s * GPLANE + own);
        const floatv r = knum[s] / kden[s];
        v[s] = select(v0, v0 * step_pow(r, omega), kden[s] > 0.0f);
        vmax = fmax(vmax, v[s]);
      }
      for (int s = 0; s < S; ++s)
        STOREV(select(v[s], (floatv)(0.0f), v[s] <= KNOT_FLOOR * vmax), knots_out + s * GPLANE + own);
    }
    obj = hsumv(acc);
  }
  group_sum(obj, scratch, partial);
}
