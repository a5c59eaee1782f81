// A plain C++ FMA loop on all host cores: what native code reaches on this CPU, printed next to
// the OpenCL device's figure so users see how much the OpenCL driver leaves on the table.
#pragma once

namespace lucent::cli {

/// fp32 GFLOP/s of a vectorized multiply-add loop on `threads` threads (0 = all cores).
double host_fma_gflops(int threads = 0, double seconds = 0.5);

}  // namespace lucent::cli
