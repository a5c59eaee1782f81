// The ceiling of the NMF kernel's loop shapes on this CPU core (docs/fitting.md, round 5): the two
// inner loops of kernels/nmf.cl (ROWPASS = 1) written with AVX-512 intrinsics, with the Y rows
// and the coefficients hot in L1 and nothing else in the loop (no G, no P, no mask, no divide),
// timed on one thread against an FMA-only loop on the same thread. So the figures are what the
// loop shape itself allows, before the kernel's other work and the OpenCL compiler: a kernel built
// from these loops cannot run its FMAs faster than this.
//
//   pass A (FH):   per offset, per term t: one load of Y_t at x + dx (unaligned, like the kernel),
//                  RB FMAs (one per point row) with the RB TA rows of X in registers;
//   pass B (sums): per offset: 2 RB coefficient loads, then per term: one load of Y_t, 2 RB FMAs
//                  (num and den of each row) into 2 RB TB sums held in registers.
// Variants: the kernel's blocks (RB 2, TA 8; RB 2, TB 4), aligned Y loads (what the cache-line
// splits cost), and the best other blocks found (a tile of RB rows x J offsets for pass A, RB 4
// TB 2 for pass B). `--json` prints the same as JSON. x86-64 with AVX-512 only (checked at run time).
//
//   build/bench/nmf_loop_ceiling [--json]
#include <immintrin.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#define AVX512 __attribute__((target("avx512f,fma")))
#if defined(__clang__)
#define UNROLL _Pragma("unroll")
#else
#define UNROLL _Pragma("GCC unroll 64")
#endif

namespace {

constexpr int T = 16;      // terms (the hardest case)
constexpr int NOFF = 35;   // offsets per window row at R = 17
constexpr int GP = 24992;  // floats per factor plane (108 x 108, R = 17: the kernel's grid)
constexpr int MAXR = 4;

struct Data {
  float* y = nullptr;  // T planes; row at offset 32 (aligned base 0)
  alignas(64) float x[MAXR][T][16];
  alignas(64) float coef[2][MAXR][NOFF + 8][16];
  alignas(64) float sums[2][MAXR][T][16];
  alignas(64) float fh[MAXR][NOFF + 8][16];
};

volatile int g_noff = NOFF;  // run-time bound, as in the kernel (no unrolling over offsets)

template <int RB, int TA, bool ALIGNED>
AVX512 void pass_a(Data& d) {
  const int noff = g_noff;
  const float* yp = d.y + 32;
  for (int tb = 0; tb < T; tb += TA) {
    __m512 xr[RB][TA];
    UNROLL for (int r = 0; r < RB; ++r) UNROLL for (int t = 0; t < TA; ++t) xr[r][t] = _mm512_load_ps(d.x[r][tb + t]);
    for (int dx = 0; dx < noff; ++dx) {
      __m512 a[RB];
      UNROLL for (int r = 0; r < RB; ++r) a[r] = tb ? _mm512_load_ps(d.fh[r][dx]) : _mm512_setzero_ps();
      UNROLL for (int t = 0; t < TA; ++t) {
        const __m512 y = ALIGNED ? _mm512_load_ps(yp - 32 + 16 * (dx & 3) + (tb + t) * GP)
                                 : _mm512_loadu_ps(yp + dx + (tb + t) * GP);
        UNROLL for (int r = 0; r < RB; ++r) a[r] = _mm512_fmadd_ps(xr[r][t], y, a[r]);
      }
      UNROLL for (int r = 0; r < RB; ++r) _mm512_store_ps(d.fh[r][dx], a[r]);
    }
  }
}

// Pass A as a register tile of RB rows x J offsets, the terms inner, X read from L1 per term.
template <int RB, int J>
AVX512 void pass_a_tile(Data& d) {
  const int noff = g_noff;
  const float* yp = d.y + 32;
  for (int dx = 0; dx + J <= noff; dx += J) {
    __m512 a[RB][J];
    UNROLL for (int r = 0; r < RB; ++r) UNROLL for (int j = 0; j < J; ++j) a[r][j] = _mm512_setzero_ps();
    UNROLL for (int t = 0; t < T; ++t) {
      __m512 xv[RB];
      UNROLL for (int r = 0; r < RB; ++r) xv[r] = _mm512_load_ps(d.x[r][t]);
      UNROLL for (int j = 0; j < J; ++j) {
        const __m512 y = _mm512_loadu_ps(yp + dx + j + t * GP);
        UNROLL for (int r = 0; r < RB; ++r) a[r][j] = _mm512_fmadd_ps(xv[r], y, a[r][j]);
      }
    }
    UNROLL for (int r = 0; r < RB; ++r) UNROLL for (int j = 0; j < J; ++j) _mm512_store_ps(d.fh[r][dx + j], a[r][j]);
  }
}

template <int RB, int TB, bool ALIGNED>
AVX512 void pass_b(Data& d) {
  const int noff = g_noff;
  const float* yp = d.y + 32;
  for (int tb = 0; tb + TB <= T; tb += TB) {
    __m512 n[RB][TB], m[RB][TB];
    UNROLL for (int r = 0; r < RB; ++r) UNROLL for (int t = 0; t < TB; ++t) {
      n[r][t] = _mm512_load_ps(d.sums[0][r][tb + t]);
      m[r][t] = _mm512_load_ps(d.sums[1][r][tb + t]);
    }
    for (int dx = 0; dx < noff; ++dx) {
      __m512 c[RB], v[RB];
      UNROLL for (int r = 0; r < RB; ++r) {
        c[r] = _mm512_load_ps(d.coef[0][r][dx]);
        v[r] = _mm512_load_ps(d.coef[1][r][dx]);
      }
      UNROLL for (int t = 0; t < TB; ++t) {
        const __m512 y = ALIGNED ? _mm512_load_ps(yp - 32 + 16 * (dx & 3) + (tb + t) * GP)
                                 : _mm512_loadu_ps(yp + dx + (tb + t) * GP);
        UNROLL for (int r = 0; r < RB; ++r) {
          n[r][t] = _mm512_fmadd_ps(c[r], y, n[r][t]);
          m[r][t] = _mm512_fmadd_ps(v[r], y, m[r][t]);
        }
      }
    }
    UNROLL for (int r = 0; r < RB; ++r) UNROLL for (int t = 0; t < TB; ++t) {
      _mm512_store_ps(d.sums[0][r][tb + t], n[r][t]);
      _mm512_store_ps(d.sums[1][r][tb + t], m[r][t]);
    }
  }
}

// FMA-only: 12 independent chains (latency 4 x 2 ports + slack), 744 x 12 FMAs per call (4x a
// pass-B call at RB 2: long enough that the call overhead does not show).
AVX512 void peak(Data& d) {
  __m512 a[12];
  const __m512 b = _mm512_load_ps(d.x[0][1]), c = _mm512_load_ps(d.x[0][2]);
  UNROLL for (int i = 0; i < 12; ++i) a[i] = _mm512_load_ps(d.x[1][i]);
  const int n = g_noff * 4 * T / 12 * 4;
  for (int k = 0; k < n; ++k) UNROLL for (int i = 0; i < 12; ++i) a[i] = _mm512_fmadd_ps(a[i], b, c);
  UNROLL for (int i = 0; i < 12; ++i) _mm512_store_ps(d.fh[0][i], a[i]);
}

struct Shape {
  const char* name;
  const char* pass;
  void (*fn)(Data&);
  double fmas;           // FMAs (16 lanes each) per call
  bool aligned = false;  // aligned Y loads: what the splits cost, not a shape the kernel can use
};

double seconds_per_call(void (*fn)(Data&), Data& d) {
  using clk = std::chrono::steady_clock;
  double best = 1e30;
  for (int rep = 0; rep < 7; ++rep) {
    const int n = 20000;
    const auto t0 = clk::now();
    for (int i = 0; i < n; ++i) fn(d);
    const double s = std::chrono::duration<double>(clk::now() - t0).count() / n;
    best = std::min(best, s);
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--json")) {
      json = true;
    } else {
      std::fprintf(stderr, "usage: %s [--json]\n", argv[0]);
      return 2;
    }
  }
#if defined(__x86_64__) || defined(__i386__)
  __builtin_cpu_init();
  if (!__builtin_cpu_supports("avx512f")) {
    std::fprintf(stderr, "nmf_loop_ceiling: this CPU has no AVX-512 (the loops are written for it)\n");
    return 1;
  }
#else
  std::fprintf(stderr, "nmf_loop_ceiling: x86-64 with AVX-512 only\n");
  return 1;
#endif
  static Data d;
  d.y = static_cast<float*>(std::aligned_alloc(64, sizeof(float) * std::size_t(GP) * T));
  if (!d.y) return 1;
  for (std::size_t i = 0; i < std::size_t(GP) * T; ++i) d.y[i] = 1e-3f * float(i % 97 + 1);
  for (int r = 0; r < MAXR; ++r)
    for (int t = 0; t < T; ++t)
      for (int l = 0; l < 16; ++l) d.x[r][t][l] = 0.01f * float(t + 1) + 1e-4f * float(l);
  for (auto& plane : d.coef)
    for (auto& row : plane)
      for (auto& off : row)
        for (float& v : off) v = 1e-3f;
  std::memset(d.sums, 0, sizeof d.sums);
  const double per_call_b = 2.0 * 2 * T * NOFF;  // RB 2: 2 RB T FMAs per offset
  const std::vector<Shape> shapes = {
      {"fma only (12 chains)", "peak", peak, double(NOFF * 4 * T / 12 * 4) * 12},
      {"kernel: RB 2, TA 8", "A", pass_a<2, 8, false>, 2.0 * T * NOFF},
      {"kernel, aligned Y: RB 2, TA 8", "A", pass_a<2, 8, true>, 2.0 * T * NOFF, true},
      {"RB 4, TA 4", "A", pass_a<4, 4, false>, 4.0 * T * NOFF},
      {"tile RB 4 x 5 offsets", "A", pass_a_tile<4, 5>, 4.0 * T * NOFF},
      {"kernel: RB 2, TB 4", "B", pass_b<2, 4, false>, per_call_b},
      {"kernel, aligned Y: RB 2, TB 4", "B", pass_b<2, 4, true>, per_call_b, true},
      {"RB 4, TB 2", "B", pass_b<4, 2, false>, 2.0 * per_call_b},
  };
  std::vector<double> gflops;
  for (const Shape& s : shapes) gflops.push_back(2.0 * 16 * s.fmas / seconds_per_call(s.fn, d) / 1e9);
  // Peak again after the shapes (a VM can slow down): the larger of the two.
  gflops[0] = std::max(gflops[0], 2.0 * 16 * shapes[0].fmas / seconds_per_call(shapes[0].fn, d) / 1e9);
  const double pk = gflops[0];
  // One iteration's FMAs: pass A 1/3, pass B 2/3 (2T of the 6T FMAs per entry and update are FH).
  auto combined = [&](int a, int b) { return 1.0 / ((1.0 / 3) / (gflops[a] / pk) + (2.0 / 3) / (gflops[b] / pk)); };
  // The best measured shape of each pass among those with the kernel's unaligned loads.
  auto best = [&](const char* pass) {
    int i_best = -1;
    for (std::size_t i = 0; i < shapes.size(); ++i)
      if (!std::strcmp(shapes[i].pass, pass) && !shapes[i].aligned &&
          (i_best < 0 || gflops[i] > gflops[std::size_t(i_best)]))
        i_best = int(i);
    return i_best;
  };
  const int best_a = best("A"), best_b = best("B");
  const double kernel_shapes = combined(1, 5), best_shapes = combined(best_a, best_b);
  if (json) {
    std::printf("{\"threads\": 1, \"terms\": %d, \"offsets\": %d, \"peak_gflops\": %.2f, \"shapes\": [", T, NOFF, pk);
    for (std::size_t i = 1; i < shapes.size(); ++i)
      std::printf("%s{\"pass\": \"%s\", \"shape\": \"%s\", \"gflops\": %.2f, \"fraction_of_peak\": %.4f}",
                  i > 1 ? ", " : "", shapes[i].pass, shapes[i].name, gflops[i], gflops[i] / pk);
    std::printf(
        "], \"combined_kernel_shapes\": %.4f, \"combined_best_shapes\": %.4f, \"best_a\": \"%s\", \"best_b\": "
        "\"%s\"}\n",
        kernel_shapes, best_shapes, shapes[std::size_t(best_a)].name, shapes[std::size_t(best_b)].name);
  } else {
    std::printf("one thread, T = %d, %d offsets per window row, L1-hot, FMAs only\n", T, NOFF);
    std::printf("%-6s %-32s %10s %10s\n", "pass", "shape", "GFLOP/s", "of peak");
    for (std::size_t i = 0; i < shapes.size(); ++i)
      std::printf("%-6s %-32s %10.1f %9.0f%%\n", shapes[i].pass, shapes[i].name, gflops[i], 100 * gflops[i] / pk);
    std::printf(
        "one iteration (A 1/3, B 2/3 of the FMAs): kernel's shapes %.0f%% of peak, best unaligned shapes"
        " %.0f%% (%s; %s)\n",
        100 * kernel_shapes, 100 * best_shapes, shapes[std::size_t(best_a)].name, shapes[std::size_t(best_b)].name);
  }
  std::free(d.y);
  return 0;
}
