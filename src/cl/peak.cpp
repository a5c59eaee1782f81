// measure_peak(): FMA-throughput and copy-bandwidth probes timed with profiling events,
// and device_saxpy(), the smallest real kernel launch through the public API.
#include <algorithm>
#include <chrono>
#include <string>

#include "cl/runtime.hpp"
#include "lucent/bench.hpp"

namespace lucent {

namespace {
constexpr int kChains = 8;

double best_of(cl::Runtime& rt, const cl::Kernel& k, cl::Range g, cl::Range l, int repeats) {
  rt.launch(k, g, l);  // warm-up: PoCL specializes per local size on the first launch
  double best = 1e30;
  for (int r = 0; r < repeats; ++r) best = std::min(best, rt.launch(k, g, l));
  return best;
}
}  // namespace

PeakResult measure_peak(const Context& ctx, int repeats, bool quick) {
  const auto t0 = std::chrono::steady_clock::now();
  // Profiling needs a queue created with CL_QUEUE_PROFILING_ENABLE.
  std::shared_ptr<cl::Runtime> rt = ctx.runtime();
  if (!rt->profiling()) rt = std::make_shared<cl::Runtime>(ctx.device(), true);
  PeakResult res;
  res.device = rt->info().device_name;
  const std::size_t local = std::min<std::size_t>(64, rt->info().max_work_group_size);
  const int cu = static_cast<int>(std::max(1u, rt->info().compute_units));
  for (int vec : {1, 4, 8, 16}) {
    const std::string opts = "-DVEC=" + std::to_string(vec) + " -DCHAINS=" + std::to_string(kChains);
    cl::Kernel k = rt->kernel("peak.cl", "peak_fma", opts);
    // Quick: 1/16 of the full probe's work. (It was 1/256, ~0.1 ms per launch, and read half the
    // FMA peak, which doubled every fraction of the roofline that `bench nmf --quick` printed.)
    const int n = static_cast<int>(local) * cu * (quick ? 16 : 64) * (16 / vec);
    const int iters = quick ? 1024 : 4096;
    cl::Buffer out = rt->alloc(sizeof(float) * static_cast<std::size_t>(n));
    k.args(out, iters, n);
    const double s = best_of(*rt, k, static_cast<std::size_t>(n), local, repeats);
    const double flops = 2.0 * n * static_cast<double>(iters) * kChains * vec;
    res.variants.push_back({vec, s > 0 ? flops / s * 1e-9 : 0.0, flops * 1e-9});
  }
  const auto best = std::max_element(res.variants.begin(), res.variants.end(),
                                     [](const PeakVariant& a, const PeakVariant& b) { return a.gflops < b.gflops; });
  res.fma_gflops = best->gflops;
  res.best_vector_width = best->vector_width;

  // float4s: 64 or 256 MiB, beyond most last-level caches (a 4 MiB quick copy read the cache).
  const std::size_t n4 = quick ? (std::size_t(1) << 22) : (std::size_t(1) << 24);
  cl::Buffer src = rt->alloc(n4 * 16), dst = rt->alloc(n4 * 16);
  rt->fill_zero(src);
  cl::Kernel copy = rt->kernel("peak.cl", "peak_copy", "-DVEC=1 -DCHAINS=1");
  copy.args(src, dst, static_cast<int>(n4));
  const double s = best_of(*rt, copy, n4, local, repeats);
  res.copy_mib = static_cast<double>(n4 * 16) / (1024.0 * 1024.0);
  res.copy_gbps = s > 0 ? 2.0 * static_cast<double>(n4 * 16) / s * 1e-9 : 0.0;
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

double measure_copy_gbps(const Context& ctx, std::size_t bytes, int repeats) {
  std::shared_ptr<cl::Runtime> rt = ctx.runtime();
  if (!rt->profiling()) rt = std::make_shared<cl::Runtime>(ctx.device(), true);
  const std::size_t local = std::min<std::size_t>(64, rt->info().max_work_group_size);
  const std::size_t n4 = std::max<std::size_t>(bytes / 16, local);
  cl::Buffer src = rt->alloc(n4 * 16), dst = rt->alloc(n4 * 16);
  rt->fill_zero(src);
  rt->fill_zero(dst);
  cl::Kernel copy = rt->kernel("peak.cl", "peak_copy", "-DVEC=1 -DCHAINS=1");
  copy.args(src, dst, static_cast<int>(n4));
  const double s = best_of(*rt, copy, n4, local, repeats);
  return s > 0 ? 2.0 * static_cast<double>(n4 * 16) / s * 1e-9 : 0.0;
}

std::vector<float> device_saxpy(const Context& ctx, float a, const std::vector<float>& x, std::vector<float> y) {
  if (x.size() != y.size())
    throw Error("device_saxpy: x has " + std::to_string(x.size()) + " elements, y has " + std::to_string(y.size()));
  auto& rt = *ctx.runtime();
  cl::Buffer bx = rt.upload(x, CL_MEM_READ_ONLY), by = rt.upload(y);
  cl::Kernel k = rt.kernel("peak.cl", "saxpy", "-DVEC=1 -DCHAINS=1");
  k.args(a, bx, by, static_cast<int>(x.size()));
  rt.launch(k, x.size(), std::min<std::size_t>(64, rt.info().max_work_group_size));
  rt.read(by, y);
  return y;
}

}  // namespace lucent
