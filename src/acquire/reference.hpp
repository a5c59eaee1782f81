// The CPU reference of the acquisition transport (plain C++, double precision): the same slab,
// boundaries, phase function and tallies as kernels/acquire.cl, tracked by textbook Woodcock
// delta tracking with one global majorant per channel, so tests compare two independent codes.
#pragma once
#include "lucent/acquire.hpp"
#include "lucent/sample.hpp"

namespace lucent::mc {

/// Single-threaded reference of lucent::acquire() (same options, same photon streams, same
/// units and info; info.device is "cpu-reference"). Slow: for tests on small samples.
Sample acquire_reference(const AcquireOptions& options, AcquireStats* stats = nullptr);

}  // namespace lucent::mc
