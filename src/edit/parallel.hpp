// A minimal parallel-for over index ranges with std::thread (the editor's loops are independent
// per point); deterministic: every index is processed exactly once, results do not depend on the
// thread count.
#pragma once
#include <algorithm>
#include <exception>
#include <thread>
#include <vector>

namespace lucent::edit {

/// Number of worker threads for `requested` (0: the hardware's).
inline int thread_count(int requested) {
  if (requested > 0) return requested;
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(std::min(n, 64u));
}

/// Calls fn(begin, end) on contiguous chunks of [0, n) from `threads` threads (interleaved chunks
/// of `grain` indices, so uneven work spreads). The first exception is rethrown.
template <class Fn>
void parallel_for(int n, int threads, Fn&& fn, int grain = 64) {
  if (n <= 0) return;
  const int t = std::max(1, std::min(thread_count(threads), (n + grain - 1) / grain));
  if (t == 1) {
    fn(0, n);
    return;
  }
  std::vector<std::thread> pool;
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(t));
  for (int w = 0; w < t; ++w)
    pool.emplace_back([&, w] {
      try {
        for (int b = w * grain; b < n; b += t * grain) fn(b, std::min(n, b + grain));
      } catch (...) {
        errors[std::size_t(w)] = std::current_exception();
      }
    });
  for (auto& th : pool) th.join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace lucent::edit
