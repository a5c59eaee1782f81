// Shared by kernels/nmf.cl and kernels/nmf_refine.cl: the vector type of VW neighbouring points
// along x (VW = 1 on GPUs: one point per work-item), the layout of src/fit/nmf_layout.hpp, the
// window loop, and the deterministic per-group reduction.
//
// Defines (from the host, chosen from the device): VW (1, 2, 4, 8, 16) points per work-item,
// TERMS (T), FLOOR (updated factor values below it become 0: no subnormals, see docs/fitting.md),
// GPLANE (floats per plane of the factor grid: a constant, so that the T rows of a neighbour are
// addressed from one pointer with immediate offsets instead of T pointers).

#if !defined(VW) || !defined(TERMS) || !defined(FLOOR) || !defined(GPLANE)
#error "VW (points per work-item), TERMS (NMF terms), FLOOR and GPLANE must be defined"
#endif

#define CAT_(a, b) a##b
#define CAT(a, b) CAT_(a, b)

#if VW == 1
typedef float floatv;
typedef int intv;
#define LOADV(p) (*(p))
#define STOREV(v, p) (*(p) = (v))
#define LANES ((int)0)
#define as_floatv as_float
#define as_intv as_int
#else
typedef CAT(float, VW) floatv;
typedef CAT(int, VW) intv;
#define LOADV(p) CAT(vload, VW)(0, (p))
#define STOREV(v, p) CAT(vstore, VW)((v), 0, (p))
#define as_floatv CAT(as_float, VW)
#define as_intv CAT(as_int, VW)
#if VW == 2
#define LANES ((int2)(0, 1))
#elif VW == 4
#define LANES ((int4)(0, 1, 2, 3))
#elif VW == 8
#define LANES ((int8)(0, 1, 2, 3, 4, 5, 6, 7))
#elif VW == 16
#define LANES ((int16)(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15))
#else
#error "VW must be 1, 2, 4, 8 or 16"
#endif
#endif

// Loops over terms are unrolled (rows of F / H live in registers) up to 32 terms; beyond, the
// arrays live in private memory and the loops stay loops.
#if TERMS <= 32
#define UNROLL_T _Pragma("unroll")
#else
#define UNROLL_T
#endif

#define NMF_EPS 1e-16f   // §III-C: eps = 1e-16 in max(P - c_sparse, eps) and in the division by FH
#define NMF_TINY 1e-30f  // keeps log() finite where q = 0

// The step r^omega of the over-relaxed multiplicative updates, r >= 0 (r = 0 gives 0): through
// exp2 / log2, because PoCL's pow() works in extended precision and took ~10% of a T = 8..16
// iteration on the CPU device (docs/fitting.md, round 4). Float precision is all a step needs.
static inline floatv step_pow(const floatv r, const float omega) {
  return omega == 1.0f ? r : exp2((floatv)(omega) * log2(r));
}

// Geometry of src/fit/nmf_layout.hpp: sample W x Hh, radius R, entry rows of Wv points in blocks
// of EB, factor grid Wp columns with `left` / `top` zero borders (GPLANE floats per grid plane).
#define GEOMETRY_ARGS \
  const int W, const int Hh, const int R, const int Wv, const int EB, const int Wp, const int left, const int top

// Deterministic tree reduction of one value per work-item; the work-group size is a power of 2.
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

static inline float hsumv(floatv v) {
#if VW == 1
  return v;
#elif VW == 2
  return v.x + v.y;
#elif VW == 4
  return (v.x + v.y) + (v.z + v.w);
#elif VW == 8
  const float4 a = v.lo + v.hi;
  return (a.x + a.y) + (a.z + a.w);
#else
  const float8 a = v.lo + v.hi;
  const float4 b = a.lo + a.hi;
  return (b.x + b.y) + (b.z + b.w);
#endif
}

// The isotropic term G_x(|d_k|) = w0 v[s] + w1 v[s + 1] (hat weights of offset k) of the VW points
// whose knots start at `knots` (plane s of the knot grid at their position).
// h.w holds the bits of the int offset s * GPLANE: no float-to-int conversion on the address path.
static inline floatv iso_value(__global const float* knots, const float4 h) {
  const __global float* v = knots + as_int(h.w);
  return h.x * LOADV(v) + h.y * LOADV(v + GPLANE);
}
