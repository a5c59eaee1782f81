// Device peak measurement, so that every benchmark can report the fraction of the device's
// own fp32 FMA throughput and copy bandwidth that it reaches.
#pragma once
#include <string>
#include <vector>

#include "lucent/context.hpp"
#include "lucent/export.hpp"

LUCENT_API_BEGIN
namespace lucent {

struct PeakVariant {
  int vector_width = 1;  ///< float, float4, float8, float16 per work-item
  double gflops = 0;
  double gflop_per_launch = 0;  ///< work of one timed launch (too little and launch overhead shows)
};

struct PeakResult {
  std::string device;
  double fma_gflops = 0;  ///< best fp32 FMA throughput over the variants (2 flop per FMA)
  int best_vector_width = 1;
  std::vector<PeakVariant> variants;
  double copy_gbps = 0;  ///< streaming copy, (read + write bytes) / s
  double copy_mib = 0;   ///< buffer size used for the copy
  double seconds = 0;    ///< wall time of the whole measurement
};

/// Runs the probes on ctx's device (a profiling queue is opened on the same device when ctx has
/// none). A warm-up launch per variant is discarded; the best of `repeats` timed launches counts.
/// `quick` uses smaller sizes (for tests). Throws ClError/BuildError on device failure.
PeakResult measure_peak(const Context& ctx, int repeats = 5, bool quick = false);

/// Streaming-copy bandwidth ((read + write bytes) / s, best of `repeats`) for a source buffer of
/// `bytes`: the bandwidth of whatever level of the memory hierarchy holds a working set of that
/// size (a 60 MB array may live in a large last-level cache, where copies beat the 256 MiB probe).
double measure_copy_gbps(const Context& ctx, std::size_t bytes, int repeats = 5);

/// y = a*x + y on the device (the smallest real kernel; used by examples/embed and tests).
std::vector<float> device_saxpy(const Context& ctx, float a, const std::vector<float>& x, std::vector<float> y);

}  // namespace lucent
LUCENT_API_END
