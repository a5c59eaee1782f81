// Device peak probes for `lucent bench peak`: an FMA throughput loop and a streaming copy.
// VEC (1, 4, 8, 16) and CHAINS are injected as -D defines by the host (src/cl/peak.cpp).
#if VEC == 1
typedef float vec_t;
#define SPLAT(x) (x)
#define HSUM(v) (v)
#else
#define CAT_(a, b) a##b
#define CAT(a, b) CAT_(a, b)
typedef CAT(float, VEC) vec_t;
#define SPLAT(x) ((vec_t)(x))
#endif

// CHAINS independent accumulators hide FMA latency; the recurrence a = a*m + c converges to
// c/(1-m) so values stay normal (no overflow, no denormals) for any iteration count.
__kernel void peak_fma(__global float* out, const int iters, const int n) {
  const int gid = get_global_id(0);
  if (gid >= n) return;
  const vec_t m = SPLAT(0.999f);
  const vec_t c = SPLAT(0.001f);
  vec_t a[CHAINS];
  for (int j = 0; j < CHAINS; ++j) a[j] = SPLAT((float)(gid & 7) * 0.1f + (float)j * 0.01f);
  for (int it = 0; it < iters; ++it) {
#pragma unroll
    for (int j = 0; j < CHAINS; ++j) a[j] = fma(a[j], m, c);
  }
  vec_t s = a[0];
  for (int j = 1; j < CHAINS; ++j) s += a[j];
#if VEC == 1
  out[gid] = s;
#elif VEC == 4
  out[gid] = s.s0 + s.s1 + s.s2 + s.s3;
#else
  out[gid] = s.s0 + s.s7;
#endif
}

__kernel void peak_copy(__global const float4* restrict src, __global float4* restrict dst, const int n) {
  const int gid = get_global_id(0);
  if (gid >= n) return;
  dst[gid] = src[gid];
}

// Used by the runtime tests and examples/embed: y = a*x + y over n elements (guarded).
__kernel void saxpy(const float a, __global const float* restrict x, __global float* restrict y, const int n) {
  const int gid = get_global_id(0);
  if (gid >= n) return;
  y[gid] = fma(a, x[gid], y[gid]);
}
