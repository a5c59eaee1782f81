// The RAII layer that owns every raw OpenCL call in lucent (CLBlast's clpp11 idea).
// Other layers use Buffer / Kernel / Runtime::launch and never call cl* themselves.
#pragma once
#include <CL/cl.h>

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "lucent/context.hpp"
#include "lucent/error.hpp"

namespace lucent::cl {

/// Throws ClError(call, status) when status != CL_SUCCESS.
void check(cl_int status, const char* call, const std::string& detail = {});

/// A device buffer (move-only). Sizes in bytes.
class Buffer {
 public:
  Buffer() = default;
  Buffer(cl_mem mem, std::size_t bytes) : mem_(mem), bytes_(bytes) {}
  Buffer(Buffer&& o) noexcept : mem_(o.mem_), bytes_(o.bytes_) { o.mem_ = nullptr; o.bytes_ = 0; }
  Buffer& operator=(Buffer&& o) noexcept;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;
  ~Buffer();
  cl_mem get() const { return mem_; }
  std::size_t bytes() const { return bytes_; }

 private:
  cl_mem mem_ = nullptr;
  std::size_t bytes_ = 0;
};

/// A kernel with a name (used in errors and timings). Arguments are set by index.
class Kernel {
 public:
  Kernel() = default;
  Kernel(cl_kernel k, std::string name) : k_(k), name_(std::move(name)) {}
  Kernel(Kernel&& o) noexcept : k_(o.k_), name_(std::move(o.name_)) { o.k_ = nullptr; }
  Kernel& operator=(Kernel&& o) noexcept;
  Kernel(const Kernel&) = delete;
  Kernel& operator=(const Kernel&) = delete;
  ~Kernel();

  Kernel& arg(unsigned index, const Buffer& b);
  /// Local memory of `bytes` bytes.
  Kernel& local(unsigned index, std::size_t bytes);
  template <class T>
  Kernel& arg(unsigned index, const T& value) { return raw_arg(index, sizeof(T), &value); }
  /// Sets all arguments in order: k.args(buf, n, 1.0f).
  template <class... A>
  Kernel& args(const A&... a) { unsigned i = 0; (arg(i++, a), ...); return *this; }

  cl_kernel get() const { return k_; }
  const std::string& name() const { return name_; }

 private:
  Kernel& raw_arg(unsigned index, std::size_t size, const void* value);
  cl_kernel k_ = nullptr;
  std::string name_;
};

/// Up to 3-D range; unused dimensions are 1.
struct Range {
  std::size_t x = 1, y = 1, z = 1;
  unsigned dims = 1;
  Range() = default;
  Range(std::size_t x_) : x(x_), dims(1) {}  // NOLINT(google-explicit-constructor)
  Range(std::size_t x_, std::size_t y_) : x(x_), y(y_), dims(2) {}
  Range(std::size_t x_, std::size_t y_, std::size_t z_) : x(x_), y(y_), z(z_), dims(3) {}
};

/// Counters a test or benchmark can read.
struct RuntimeStats {
  int programs_built = 0;      ///< compiled from source
  int programs_from_cache = 0; ///< loaded from the on-disk cache
  int cache_entries_discarded = 0;
};

/// Accumulated device time of launches by name (profiling queues only).
struct KernelTiming {
  std::uint64_t launches = 0;
  double seconds = 0;
};

class Runtime {
 public:
  /// Opens `info`'s device with its own context and queue.
  Runtime(const DeviceInfo& info, bool profiling);
  /// Adopts (retains) an existing context and queue.
  Runtime(cl_context ctx, cl_command_queue queue);
  ~Runtime();
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;

  const DeviceInfo& info() const { return info_; }
  bool profiling() const { return profiling_; }
  cl_context context() const { return ctx_; }
  cl_command_queue queue() const { return queue_; }
  cl_device_id device() const { return dev_; }

  /// Creates kernel `kernel_name` from kernels/`file` built with `options` (e.g. "-DT=16").
  /// Programs are built once per (file, options) in this process and cached on disk.
  Kernel kernel(const std::string& file, const std::string& kernel_name, const std::string& options = {});
  /// Whether kernel() would find the program (file, options) built in this process or in the
  /// on-disk cache, i.e. without compiling (a damaged cache entry still reads as present).
  bool program_cached(const std::string& file, const std::string& options) const;

  /// A device buffer. On devices that work in host memory, one of kPageBackedBytes or more lives
  /// in pages mapped for it alone (CL_MEM_USE_HOST_PTR), returned to the system when it is freed.
  Buffer alloc(std::size_t bytes, cl_mem_flags flags = CL_MEM_READ_WRITE);
  static constexpr std::size_t kPageBackedBytes = std::size_t(4) << 20;
  /// Allocates and uploads.
  Buffer upload(const void* data, std::size_t bytes, cl_mem_flags flags = CL_MEM_READ_WRITE);
  template <class T>
  Buffer upload(const std::vector<T>& v, cl_mem_flags flags = CL_MEM_READ_WRITE) {
    return upload(v.data(), v.size() * sizeof(T), flags);
  }
  void write(const Buffer& b, const void* data, std::size_t bytes, std::size_t offset = 0);
  void read(const Buffer& b, void* data, std::size_t bytes, std::size_t offset = 0);
  template <class T>
  void read(const Buffer& b, std::vector<T>& v) { read(b, v.data(), v.size() * sizeof(T)); }
  void fill_zero(const Buffer& b);
  /// Copies the whole of `src` into `dst` (same size) on the device, in queue order.
  void copy(const Buffer& src, const Buffer& dst);

  /// Enqueues `k` over `global` work-items in groups of `local` (0 = let the driver pick).
  /// Each global dimension is rounded up to a multiple of local: kernels must guard
  /// `get_global_id(d) < n`. With a profiling queue this waits and returns the device
  /// seconds of the launch (also accumulated in timings()); otherwise returns 0 without waiting.
  double launch(const Kernel& k, Range global, Range local = Range(0));
  void finish();

  const RuntimeStats& stats() const { return stats_; }
  const std::map<std::string, KernelTiming>& timings() const { return timings_; }
  void reset_timings() { timings_.clear(); }

  /// The full source of a kernel file after resolving `#include "x"` lines (embedded
  /// table, or $LUCENT_KERNEL_DIR when set).
  static std::string kernel_source(const std::string& file);

 private:
  cl_program program(const std::string& file, const std::string& options);
  std::string program_key(const std::string& file, const std::string& source, const std::string& opts) const;
  cl_program build_program(const std::string& file, const std::string& source, const std::string& options);

  DeviceInfo info_;
  cl_context ctx_ = nullptr;
  cl_command_queue queue_ = nullptr;
  cl_device_id dev_ = nullptr;
  bool profiling_ = false;
  bool host_unified_ = false;
  std::map<std::string, cl_program> programs_;
  RuntimeStats stats_;
  std::map<std::string, KernelTiming> timings_;
};

/// Rounds n up to a multiple of m (m > 0).
inline std::size_t round_up(std::size_t n, std::size_t m) { return (n + m - 1) / m * m; }

}  // namespace lucent::cl
