// A plain C++ FMA loop on all host cores: what native code reaches on this CPU, printed next to
// the OpenCL device's figure so users see how much the OpenCL driver leaves on the table.
#pragma once

#include <cstddef>

namespace lucent::cli {

/// fp32 GFLOP/s of a vectorized multiply-add loop on `threads` threads (0 = all cores).
double host_fma_gflops(int threads = 0, double seconds = 0.5);

/// Peak resident memory of this process so far, in bytes (getrusage's ru_maxrss counts KiB on
/// Linux: reading it as kB once made a 2.04x peak look like 1.99x, docs/fitting.md).
std::size_t peak_rss_bytes();

}  // namespace lucent::cli
