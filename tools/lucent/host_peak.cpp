// host_fma_gflops(): independent multiply-add chains that GCC vectorizes; target_clones picks the
// widest instruction set the running CPU has, so the binary stays portable.
#include "host_peak.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

namespace lucent::cli {

namespace {
// N independent chains of W-float vectors held in registers: enough to cover FMA latency on
// two ports (AVX2: 10 ymm chains of 16 registers; AVX-512: 8 zmm chains of 32). A macro, not a
// template, so that each body is compiled for its function's target ISA.
#define LUCENT_FMA_CHAINS(V, W, N)                                                      \
  V m = {}, c = {}, a[N];                                                               \
  m += 0.999f;                                                                          \
  c += 0.001f;                                                                          \
  for (int j = 0; j < N; ++j) a[j] = m * 0.0f + (seed + 0.1f * static_cast<float>(j));  \
  for (long it = 0; it < iters; ++it)                                                   \
    _Pragma("GCC unroll 16") for (int j = 0; j < N; ++j) a[j] = a[j] * m + c;           \
  float r = 0;                                                                          \
  for (int j = 0; j < N; ++j)                                                           \
    for (int l = 0; l < W; ++l) r += a[j][l];                                           \
  return r;

typedef float v16 __attribute__((vector_size(64)));
typedef float v8 __attribute__((vector_size(32)));
typedef float v4 __attribute__((vector_size(16)));

__attribute__((target("avx512f,fma"))) float block512(float seed, long iters) { LUCENT_FMA_CHAINS(v16, 16, 8) }
__attribute__((target("avx2,fma"))) float block256(float seed, long iters) { LUCENT_FMA_CHAINS(v8, 8, 10) }
float block128(float seed, long iters) { LUCENT_FMA_CHAINS(v4, 4, 8) }

int lanes_per_iter() {
  if (__builtin_cpu_supports("avx512f")) return 16 * 8;
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return 8 * 10;
  return 4 * 8;
}
float fma_block(float s, long n) {
  static const int lanes = lanes_per_iter();
  return lanes == 128 ? block512(s, n) : lanes == 80 ? block256(s, n) : block128(s, n);
}
}  // namespace

double host_fma_gflops(int threads, double seconds) {
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const long iters = 1 << 16;
  std::atomic<long> blocks{0};
  std::atomic<bool> stop{false};
  std::vector<std::thread> pool;
  std::atomic<float> sink{0};
  const auto t0 = std::chrono::steady_clock::now();
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      float s = 0;
      while (!stop.load(std::memory_order_relaxed)) {
        s += fma_block(0.01f * static_cast<float>(t), iters);
        blocks.fetch_add(1, std::memory_order_relaxed);
      }
      sink.store(s);
    });
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  stop = true;
  for (auto& th : pool) th.join();
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return 2.0 * lanes_per_iter() * static_cast<double>(iters) * static_cast<double>(blocks.load()) / el * 1e-9;
}

std::size_t peak_rss_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return std::size_t(u.ru_maxrss) * 1024;
}

}  // namespace lucent::cli
