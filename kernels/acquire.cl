// Monte Carlo acquisition (host: src/acquire/acquire.cpp; CPU twin: src/acquire/reference.cpp).
// A work-item traces the photons of one (entry point, channel, chunk) LANES at a time, one photon
// per vector lane, refilling a lane when its photon ends: analog delta tracking through a voxel
// slab over a grid of per-channel majorants, Henyey-Greenstein scattering, Fresnel faces. Exits
// are tallied with integer atomics (order independent, so results do not depend on scheduling).
#ifndef LANES
#define LANES 8
#endif
#include "rng.h"

#define CAT_(a, b) a##b
#define CAT(a, b) CAT_(a, b)
typedef CAT(float, LANES) floatv;
typedef CAT(int, LANES) intv;
#define VLOAD CAT(vload, LANES)
#define VSTORE CAT(vstore, LANES)
#define TO_FLOAT CAT(convert_float, LANES)
#define TO_INT CAT(convert_int, LANES)
// Lane lists: LANE_CSV(F) expands to F(0), F(1), ... and LANE_EACH(F) to F(0) F(1) ..., with
// hex lane names so that v.s##n names a component. Gathers build vectors from components in
// registers: storing lanes to a private array and reloading it as a vector would stall on
// store-to-load forwarding, which cost more than all the arithmetic of a step.
#define LANE_CSV2(F) F(0), F(1)
#define LANE_CSV4(F) LANE_CSV2(F), F(2), F(3)
#define LANE_CSV8(F) LANE_CSV4(F), F(4), F(5), F(6), F(7)
#define LANE_CSV16(F) LANE_CSV8(F), F(8), F(9), F(a), F(b), F(c), F(d), F(e), F(f)
#define LANE_EACH2(F) F(0) F(1)
#define LANE_EACH4(F) LANE_EACH2(F) F(2) F(3)
#define LANE_EACH8(F) LANE_EACH4(F) F(4) F(5) F(6) F(7)
#define LANE_EACH16(F) LANE_EACH8(F) F(8) F(9) F(a) F(b) F(c) F(d) F(e) F(f)
#define LANE_CSV CAT(LANE_CSV, LANES)
#define LANE_EACH CAT(LANE_EACH, LANES)

// Distances beyond any slab; finite so that 0 * BIG stays 0 (no inf * 0 = NaN in the tracking).
#define BIG 1.0e30f
// Step budget per photon of a chunk (steps of all lanes together; see mc_trace).
#ifndef MAX_STEPS_PER_PHOTON
#define MAX_STEPS_PER_PHOTON 65536u
#endif
// Stride of the medium table per channel: voxel ids are bytes.
#define MEDIA 256

// Fate of a lane's photon after a step; counted per (channel, point) in fate[][][4] in the
// order out-of-window, transmitted, absorbed, lost (src/acquire/slab.hpp Fate).
#define F_NONE 0
#define F_WINDOW 1
#define F_OUT 2
#define F_TRANSMITTED 3
#define F_ABSORBED 4
#define F_LOST 5

// Unpolarized Fresnel reflectance for light inside index eta leaving into index 1 with
// cos_i = |w.z| (Hecht, Optics, eq. 4.34 and 4.40; pbrt-v3 FrDielectric); 1 on total internal
// reflection.
INLINE floatv fresnel_exit(floatv cos_i, float eta) {
  if (eta == 1.0f) return (floatv)0.0f;
  const floatv sin2_t = eta * eta * fmax(1.0f - cos_i * cos_i, 0.0f);
  const floatv cos_t = sqrt(fmax(1.0f - sin2_t, 0.0f));
  const floatv rs = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
  const floatv rp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
  return select(0.5f * (rs * rs + rp * rp), (floatv)1.0f, sin2_t >= 1.0f);
}

// Henyey-Greenstein cosine by inversion of its CDF (Henyey & Greenstein 1941; Jensen et al. 2001,
// MC appendix); isotropic where |g| < 1e-3 (the formula loses precision there).
INLINE floatv sample_hg_cos(floatv g, floatv u) {
  const floatv s = (1.0f - g * g) / (1.0f - g + 2.0f * g * u);
  const floatv hg = clamp((1.0f + g * g - s * s) / (2.0f * g), -1.0f, 1.0f);
  return select(hg, 1.0f - 2.0f * u, fabs(g) < 1.0e-3f);
}

// Turns (wx, wy, wz) to polar cosine ct and azimuth phi about itself (MCML, Wang, Jacques & Zheng
// 1995, eq. 3.24-3.25) where `take` is set; renormalized so rounding does not accumulate.
INLINE void scatter_dir(floatv* wx, floatv* wy, floatv* wz, floatv ct, floatv phi, intv take) {
  const floatv st = sqrt(fmax(1.0f - ct * ct, 0.0f));
  const floatv cp = native_cos(phi), sp = native_sin(phi);  // phi in [0, 2 pi): see SAMPLING_MATH
  const floatv r = sqrt(fmax(1.0f - *wz * *wz, 1.0e-12f));
  const intv pole = fabs(*wz) > 0.99999f;
  floatv nx = select(st * (*wx * *wz * cp - *wy * sp) / r + *wx * ct, st * cp, pole);
  floatv ny = select(st * (*wy * *wz * cp + *wx * sp) / r + *wy * ct, st * sp, pole);
  floatv nz = select(-st * cp * r + *wz * ct, select(-ct, ct, *wz > 0.0f), pole);  // about +-z
  const floatv inv = rsqrt(nx * nx + ny * ny + nz * nz);
  *wx = select(*wx, nx * inv, take);
  *wy = select(*wy, ny * inv, take);
  *wz = select(*wz, nz * inv, take);
}

// Cell holding coordinate p (cells of edge 1/inv_size, n of them; clamped: the outer cells extend
// without end, as the material does). After the clamp the value is >= 0, where truncation is floor
// (PoCL's floor for vectors is a long software sequence on this target).
INLINE intv cell_of(floatv p, float inv_size, int n) {
  return TO_INT(clamp(p * inv_size, 0.0f, (float)(n - 1)));
}

// min(a, b) for operands that are never NaN (cheaper than fmin's NaN rules).
INLINE floatv min2(floatv a, floatv b) {
  return select(a, b, b < a);
}

// Ray distance from p to the next face of cell c along direction d (inv_d = 1/d); BIG when that
// side is open.
INLINE floatv face_dist(intv c, int n, float size, floatv p, floatv d, floatv inv_d) {
  const intv up = d > 0.0f;
  const floatv face = TO_FLOAT(c + (up & 1)) * size;
  const intv open = select(c <= 0, c >= n - 1, up) | (d == 0.0f);
  return select(fmax((face - p) * inv_d, 0.0f), (floatv)BIG, open);
}

INLINE floatv gather_f(__global const float* a, intv i) {
#define GATHER_F(n) a[i.s##n]
  return (floatv)(LANE_CSV(GATHER_F));
#undef GATHER_F
}

// Channel-c coefficients (sigma_t, sigma_a, g) of the voxels holding the points (clamped
// laterally and in depth).
INLINE void media_at(floatv x, floatv y, floatv z, __global const uchar* ids, __constant float4* medium, int c,
                     int4 grid, float4 grid_inv, floatv* sigma_t, floatv* sigma_a, floatv* g) {
  const intv v = (cell_of(z, grid_inv.z, grid.z) * grid.y + cell_of(y, grid_inv.y, grid.y)) * grid.x +
                 cell_of(x, grid_inv.x, grid.x);
  __constant float4* table = medium + c * MEDIA;
#define MEDIUM_ID(n) ids[v.s##n]
  const intv id = (intv)(LANE_CSV(MEDIUM_ID));
#define SIGMA_T(n) table[id.s##n].x
#define SIGMA_A(n) table[id.s##n].y
#define G(n) table[id.s##n].z
  *sigma_t = (floatv)(LANE_CSV(SIGMA_T));
  *sigma_a = (floatv)(LANE_CSV(SIGMA_A));
  *g = (floatv)(LANE_CSV(G));
#undef MEDIUM_ID
#undef SIGMA_T
#undef SIGMA_A
#undef G
}

// One photon's state per lane.
// Kept small on purpose: everything here lives in registers (or spills) across the whole loop.
typedef struct {
  floatv px, py, pz, wx, wy, wz;  // position (mm) and direction
  floatv tau;                     // optical depth left in the current flight
  intv alive;
  uintv scatters, nulls;  // real scattering events and null collisions, all photons
  rngv_t rng;
} lanes_t;

// Photon chunk of this work-item and where its results go.
typedef struct {
  ulong key;           // rng_point_key(seed, point, channel)
  uint next, last;     // photon indices still to start
  float ex, ey;        // entry point (mm)
  __global uint* row;  // window bins of this (channel, point)
  uint counts[4];      // out, transmitted, absorbed, lost
} source_t;

// Books the photons of lanes in `done` (tally or fate count) and starts the next photons of the
// chunk there; lanes without a photon left die. Only started lanes' streams advance, so a photon's
// random numbers never depend on its neighbours.
INLINE void refill(lanes_t* L, source_t* src, intv done, intv fate, intv k) {
  intv take = (intv)0;
#define REFILL_LANE(n)                     \
  if (done.s##n) {                         \
    if (fate.s##n == F_WINDOW)             \
      atomic_inc(&src->row[k.s##n]);       \
    else if (fate.s##n != F_NONE)          \
      ++src->counts[fate.s##n - F_OUT];    \
    if (src->next < src->last) {           \
      uint st[4];                          \
      rng_seed(src->key, src->next++, st); \
      L->rng.s0.s##n = st[0];              \
      L->rng.s1.s##n = st[1];              \
      L->rng.s2.s##n = st[2];              \
      L->rng.s3.s##n = st[3];              \
      take.s##n = -1;                      \
    }                                      \
  }
  LANE_EACH(REFILL_LANE)
#undef REFILL_LANE
  L->alive = (L->alive & ~done) | take;
  rngv_t fresh = L->rng;  // only started lanes draw the first flight's optical depth
  const floatv u = rng_uniform(&fresh);
  rng_select(&L->rng, &fresh, take);
  L->px = select(L->px, (floatv)src->ex, take);
  L->py = select(L->py, (floatv)src->ey, take);
  L->pz = select(L->pz, (floatv)0.0f, take);
  L->wx = select(L->wx, (floatv)0.0f, take);  // normal incidence: no refraction
  L->wy = select(L->wy, (floatv)0.0f, take);
  L->wz = select(L->wz, (floatv)1.0f, take);
  L->tau = select(L->tau, -native_log(1.0f - u), take);
}

// The slab as the kernel sees it (see mc_trace for the packing of the vector arguments).
typedef struct {
  __global const uchar* ids;
  __constant float4* medium;  // [c][MEDIA]: (sigma_t, sigma_a, g, -)
  __global const float* maj;  // [c][cz][cy][cx]
  int4 grid, cells, sample;
  float4 grid_inv, cell_mm, cell_inv;
  float inv_pitch, eta, thickness;
  intv bottom_matched;  // all lanes -1 when the bottom is index-matched
  int c;
} slab_t;

// Window bin of an exit through the top at (x, y) for the entry pixel of `src`, or -1 when the
// exit pixel is outside the window or outside the sample.
INLINE intv exit_bin(const slab_t* s, floatv x, floatv y, const source_t* src) {
  const floatv fx = x * s->inv_pitch, fy = y * s->inv_pitch;
  const uint R = (uint)s->sample.z;
  const intv inside = (fx >= 0.0f) & (fy >= 0.0f) & (fx < (float)s->sample.x) & (fy < (float)s->sample.y);
  // Truncation is floor for the (clamped, non-negative) coordinates of exits inside the sample.
  const intv dx = TO_INT(clamp(fx, 0.0f, (float)s->sample.x)) - (int)(src->ex * s->inv_pitch);
  const intv dy = TO_INT(clamp(fy, 0.0f, (float)s->sample.y)) - (int)(src->ey * s->inv_pitch);
  const intv in_window = inside & (abs(dx) <= R) & (abs(dy) <= R);
  return select((intv)-1, (dy + (int)R) * (2 * (int)R + 1) + dx + (int)R, in_window);
}

// Where a lane's flight stopped (advance()).
#define AT_COLLISION 1
#define AT_FACE 2
#define AT_LOST 3

// Moves every live lane to its next event by delta tracking (Woodcock et al. 1965) over the
// majorant grid: the optical depth tau is spent cell by cell against each cell's majorant m until
// it runs out inside a cell (a tentative collision, where the lane stops; *m_out = m) or the lane
// reaches the top or bottom face. Crossing a cell face only updates tau and the cell, so the loop
// is cheap and the costly collision work (step) runs once per event for all lanes together.
INLINE intv advance(const slab_t* s, lanes_t* L, floatv* m_out) {
  const int plane = s->cells.x * s->cells.y;
  const floatv inv_x = 1.0f / L->wx, inv_y = 1.0f / L->wy, inv_z = 1.0f / L->wz;
  const floatv t_face = fmax(
      select(select((floatv)BIG, -L->pz * inv_z, L->wz < 0.0f), (s->thickness - L->pz) * inv_z, L->wz > 0.0f), 0.0f);
  // Amanatides & Woo 1987: per axis the flight distance to the next cell face (t_x..) and
  // between faces (dt_x..); the cell ahead of the position (nudged along w), so that a lane resting
  // on a face starts in the cell it is entering.
  const float nudge = 1.0e-3f * fmin(s->cell_mm.x, s->cell_mm.z);
  intv cx = cell_of(mad(nudge, L->wx, L->px), s->cell_inv.x, s->cells.x);
  intv cy = cell_of(mad(nudge, L->wy, L->py), s->cell_inv.y, s->cells.y);
  intv cz = cell_of(mad(nudge, L->wz, L->pz), s->cell_inv.z, s->cells.z);
  floatv t_x = face_dist(cx, s->cells.x, s->cell_mm.x, L->px, L->wx, inv_x);
  floatv t_y = face_dist(cy, s->cells.y, s->cell_mm.y, L->py, L->wy, inv_y);
  floatv t_z = face_dist(cz, s->cells.z, s->cell_mm.z, L->pz, L->wz, inv_z);
  const floatv dt_x = s->cell_mm.x * fabs(inv_x), dt_y = s->cell_mm.y * fabs(inv_y), dt_z = s->cell_mm.z * fabs(inv_z);
  const intv sx = select((intv)-1, (intv)1, L->wx > 0.0f), sy = select((intv)-1, (intv)1, L->wy > 0.0f);
  const intv sz = select((intv)-1, (intv)1, L->wz > 0.0f);
  intv pending = L->alive, at = (intv)0;
  floatv t = (floatv)0.0f, m_hit = (floatv)1.0f, t_hit = (floatv)0.0f;
  for (;;) {
    const floatv m = gather_f(s->maj, (s->c * s->cells.z + cz) * plane + cy * s->cells.x + cx);
    const floatv t_cell = min2(min2(t_x, t_y), t_z), t_next = min2(t_cell, t_face);
    const floatv seg = m * (t_next - t);
    const intv collide = pending & (L->tau < seg);
    const intv face = pending & ~collide & (t_next == t_face) & (t_face < BIG);
    const intv lost = pending & ~collide & (t_next >= BIG);
    const intv cross = pending & ~collide & ~face & ~lost;
    L->tau = select(L->tau, L->tau - seg, cross | face);
    m_hit = select(m_hit, m, collide);
    t_hit = select(t_hit, t, collide);
    at = select(at, (intv)AT_COLLISION, collide);
    at = select(at, (intv)AT_FACE, face);
    at = select(at, (intv)AT_LOST, lost);
    if (!any(cross)) break;
    t = select(t, t_next, cross);
    const intv cross_x = cross & (t_next == t_x), cross_y = cross & ~cross_x & (t_next == t_y);
    const intv cross_z = cross & ~cross_x & ~cross_y;
    cx += sx & cross_x;
    cy += sy & cross_y;
    cz += sz & cross_z;
    // The next face on the crossed axis, or none once the lane is in an outer (open) cell.
    t_x = select(t_x, select(t_x + dt_x, (floatv)BIG, select(cx <= 0, cx >= s->cells.x - 1, sx > 0)), cross_x);
    t_y = select(t_y, select(t_y + dt_y, (floatv)BIG, select(cy <= 0, cy >= s->cells.y - 1, sy > 0)), cross_y);
    t_z = select(t_z, select(t_z + dt_z, (floatv)BIG, select(cz <= 0, cz >= s->cells.z - 1, sz > 0)), cross_z);
    pending = cross;
  }
  // One move per step: to the tentative collision inside its cell, or to the slab face.
  const intv hit = at == AT_COLLISION;
  const floatv dist = select(select((floatv)0.0f, t_hit + L->tau / m_hit, hit), t_face, at == AT_FACE);
  L->px = mad(dist, L->wx, L->px);
  L->py = mad(dist, L->wy, L->py);
  L->pz = mad(dist, L->wz, L->pz);
  *m_out = m_hit;
  return at;
}

// One event of every live lane after advance(). A tentative collision is absorbed, scattered or
// null with probabilities sigma_a/m, sigma_s/m, 1 - sigma_t/m (Coleman 1968); at a slab face the
// photon is Fresnel-reflected or leaves. One uniform decides either (a lane does one or the
// other); every lane draws exactly 4 numbers per step. Returns the lanes whose photon ended.
INLINE intv step(const slab_t* s, lanes_t* L, const source_t* src, intv* fate_out, intv* k_out) {
  floatv m;
  const intv at = advance(s, L, &m);
  const intv collide = at == AT_COLLISION, face = at == AT_FACE, lost_flight = at == AT_LOST;
  const floatv u_dec = rng_uniform(&L->rng), u_tau = rng_uniform(&L->rng);
  const floatv u_ct = rng_uniform(&L->rng), u_phi = rng_uniform(&L->rng);

  floatv sigma_t, sigma_a, g;
  media_at(L->px, L->py, L->pz, s->ids, s->medium, s->c, s->grid, s->grid_inv, &sigma_t, &sigma_a, &g);
  const floatv x = u_dec * m;
  const intv absorbed = collide & (x < sigma_a);
  const intv scatter = collide & ~absorbed & (x < sigma_t);
  const intv null = collide & ~absorbed & ~scatter;
  scatter_dir(&L->wx, &L->wy, &L->wz, sample_hg_cos(g, u_ct), 6.28318530718f * u_phi, scatter);
  L->tau = select(L->tau, -native_log(1.0f - u_tau), scatter | null);
  L->scatters -= CAT(as_uint, LANES)(scatter);  // masks are -1: subtracting counts one
  L->nulls -= CAT(as_uint, LANES)(null);
  intv fate = select((intv)F_NONE, (intv)F_ABSORBED, absorbed);
  fate = select(fate, (intv)F_LOST, lost_flight);
  intv done = absorbed | lost_flight;
  *k_out = (intv)0;
  if (any(face)) {
    const intv bottom = face & (L->wz > 0.0f);
    L->pz = select(L->pz, select((floatv)0.0f, (floatv)s->thickness, bottom), face);
    const floatv R = select(fresnel_exit(fabs(L->wz), s->eta), 0.0f, bottom & s->bottom_matched);
    const intv reflect = face & (u_dec < R);
    L->wz = select(L->wz, -L->wz, reflect);
    const intv escape_top = face & ~reflect & ~bottom, escape_bottom = face & ~reflect & bottom;
    *k_out = exit_bin(s, L->px, L->py, src);
    fate = select(fate, (intv)F_TRANSMITTED, escape_bottom);
    fate = select(fate, select((intv)F_OUT, (intv)F_WINDOW, *k_out >= 0), escape_top);
    done |= escape_top | escape_bottom;
  }
  *fate_out = fate;
  return done;
}

// grid: voxels (nx, ny, nz, -); grid_inv: (1/voxel_xy, 1/voxel_xy, 1/voxel_z, thickness mm);
// cells, cell_mm, cell_inv: majorant cells, their edges (mm) and inverses; sample: (W, H, R,
// first point of the batch); optics: (pitch mm, eta, bottom is Fresnel ? 1 : 0, -); work: (points
// in the batch, photons per point, photons per item, items per (point, channel)).
// Writes tally [c][b][K] and fate [c][b][4] (zeroed by the host), events [item][2] (real
// scattering events, null collisions).
__kernel void mc_trace(__global const uchar* ids, __constant float4* medium, __global const float* maj,
                       __global uint* tally, __global uint* fate, __global ulong* events, int4 grid, float4 grid_inv,
                       int4 cells, float4 cell_mm, float4 cell_inv, int4 sample, float4 optics, uint4 work,
                       ulong seed) {
  const uint item = (uint)get_global_id(0), chunks = work.w, batch = work.x;
  if (item >= 3u * batch * chunks) return;
  const uint chunk = item % chunks, b = (item / chunks) % batch, c = item / (chunks * batch);
  const int point = sample.w + (int)b;
  const int K = (2 * sample.z + 1) * (2 * sample.z + 1);

  slab_t s;
  s.ids = ids;
  s.medium = medium;
  s.maj = maj;
  s.grid = grid;
  s.cells = cells;
  s.sample = sample;
  s.grid_inv = grid_inv;
  s.cell_mm = cell_mm;
  s.cell_inv = cell_inv;
  s.inv_pitch = 1.0f / optics.x;
  s.eta = optics.y;
  s.thickness = grid_inv.w;
  s.bottom_matched = (intv)(optics.z != 0.0f ? 0 : -1);
  s.c = (int)c;

  source_t src;
  src.key = rng_point_key(seed, (ulong)point, c);
  src.next = chunk * work.z;
  src.last = min(src.next + work.z, work.y);
  src.ex = ((float)(point % sample.x) + 0.5f) * optics.x;
  src.ey = ((float)(point / sample.x) + 0.5f) * optics.x;
  src.row = tally + ((size_t)c * batch + b) * (size_t)K;
  for (int j = 0; j < 4; ++j) src.counts[j] = 0;

  lanes_t L;
  L.alive = (intv)0;
  L.scatters = L.nulls = (uintv)0u;
  L.px = L.py = L.pz = L.wx = L.wy = L.wz = L.tau = (floatv)0.0f;
  L.rng.s0 = L.rng.s1 = L.rng.s2 = L.rng.s3 = (uintv)1u;
  intv done = (intv)-1, ends = (intv)F_NONE, k = (intv)0;
  // Safety net against endless walks (e.g. a huge, nearly absorption-free custom slab): after
  // MAX_STEPS_PER_PHOTON steps per photon of the chunk, the photons still in flight are lost.
  const ulong max_steps = (ulong)(src.last - src.next) * MAX_STEPS_PER_PHOTON;
  for (ulong steps = 0;; ++steps) {
    if (any(done)) {
      refill(&L, &src, done, ends, k);
      if (!any(L.alive)) break;
    }
    done = step(&s, &L, &src, &ends, &k);
    if (steps >= max_steps) {
      ends = select((intv)F_LOST, ends, done);
      done = L.alive;
    }
    L.alive &= ~done;
  }

  __global uint* f = fate + ((size_t)c * batch + b) * 4;
  for (int j = 0; j < 4; ++j)
    if (src.counts[j]) atomic_add(&f[j], src.counts[j]);
  ulong real = 0, nulls = 0;
#define SUM_LANE(n)        \
  real += L.scatters.s##n; \
  nulls += L.nulls.s##n;
  LANE_EACH(SUM_LANE)
#undef SUM_LANE
  events[2 * (size_t)item] = real;
  events[2 * (size_t)item + 1] = nulls;
}

// Test support: the first n outputs of the photon streams (point_keys[i], photons[i]) as the
// trace kernel seeds and draws them (scalar seeding, LANES-wide generator), so tests can check
// rng.h against its C++ twin bit for bit. out[i * n + j] is the j-th output of stream i.
__kernel void rng_probe(__global const ulong* point_keys, __global const ulong* photons, __global uint* out, uint n,
                        uint count) {
  const uint g = (uint)get_global_id(0);
  if (g * LANES >= count) return;
  uint s0[LANES], s1[LANES], s2[LANES], s3[LANES];
  for (int l = 0; l < LANES; ++l) {
    const uint i = min(g * LANES + l, count - 1);
    uint st[4];
    rng_seed(point_keys[i], photons[i], st);
    s0[l] = st[0];
    s1[l] = st[1];
    s2[l] = st[2];
    s3[l] = st[3];
  }
  rngv_t r;
  r.s0 = VLOAD(0, s0);
  r.s1 = VLOAD(0, s1);
  r.s2 = VLOAD(0, s2);
  r.s3 = VLOAD(0, s3);
  for (uint j = 0; j < n; ++j) {
    uint v[LANES];
    VSTORE(rng_next(&r), 0, v);
    for (int l = 0; l < LANES; ++l)
      if (g * LANES + l < count) out[(g * LANES + l) * n + j] = v[l];
  }
}
