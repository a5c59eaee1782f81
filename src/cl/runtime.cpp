// Runtime: context/queue ownership, buffers, kernels, program building through the disk cache,
// and the single launch path (rounded-up global sizes, named errors, optional profiling).
#include "cl/runtime.hpp"

#include <memory>
#include <string>
#include <vector>

#if defined(__unix__) || defined(__APPLE__)
#include <sys/mman.h>
#endif

#include "cl/device_query.hpp"
#include "cl/program_cache.hpp"

namespace lucent::cl {

void check(cl_int status, const char* call, const std::string& detail) {
  if (status != CL_SUCCESS) throw ClError(call, status, detail);
}

// ---- Buffer / Kernel -------------------------------------------------------------------------
Buffer& Buffer::operator=(Buffer&& o) noexcept {
  if (this != &o) {
    if (mem_) clReleaseMemObject(mem_);
    mem_ = o.mem_;
    bytes_ = o.bytes_;
    o.mem_ = nullptr;
    o.bytes_ = 0;
  }
  return *this;
}
Buffer::~Buffer() {
  if (mem_) clReleaseMemObject(mem_);
}

Kernel& Kernel::operator=(Kernel&& o) noexcept {
  if (this != &o) {
    if (k_) clReleaseKernel(k_);
    k_ = o.k_;
    name_ = std::move(o.name_);
    o.k_ = nullptr;
  }
  return *this;
}
Kernel::~Kernel() {
  if (k_) clReleaseKernel(k_);
}
Kernel& Kernel::arg(unsigned index, const Buffer& b) {
  cl_mem m = b.get();
  check(clSetKernelArg(k_, index, sizeof m, &m), "clSetKernelArg", name_ + " argument " + std::to_string(index));
  return *this;
}
Kernel& Kernel::local(unsigned index, std::size_t bytes) {
  check(clSetKernelArg(k_, index, bytes, nullptr), "clSetKernelArg", name_ + " local argument " + std::to_string(index));
  return *this;
}
Kernel& Kernel::raw_arg(unsigned index, std::size_t size, const void* value) {
  check(clSetKernelArg(k_, index, size, value), "clSetKernelArg", name_ + " argument " + std::to_string(index));
  return *this;
}

// ---- Runtime ---------------------------------------------------------------------------------
namespace {
// Whether the device works in host memory (CPU devices), where a buffer may live in pages the
// host maps for it (Runtime::alloc).
bool host_unified(cl_device_id dev) {
  cl_bool unified = CL_FALSE;
  return clGetDeviceInfo(dev, CL_DEVICE_HOST_UNIFIED_MEMORY, sizeof unified, &unified, nullptr) == CL_SUCCESS &&
         unified == CL_TRUE;
}
}  // namespace

Runtime::Runtime(const DeviceInfo& info, bool profiling) : info_(info), profiling_(profiling) {
  auto [platform, device] = handles_of(info);
  dev_ = device;
  const cl_context_properties props[] = {CL_CONTEXT_PLATFORM, reinterpret_cast<cl_context_properties>(platform), 0};
  cl_int st = CL_SUCCESS;
  ctx_ = clCreateContext(props, 1, &dev_, nullptr, nullptr, &st);
  check(st, "clCreateContext", info.device_name);
  // clCreateCommandQueue is deprecated in 2.0+ but is the one call every 1.2 driver has.
  queue_ = clCreateCommandQueue(ctx_, dev_, profiling ? CL_QUEUE_PROFILING_ENABLE : 0, &st);
  if (st != CL_SUCCESS) {
    clReleaseContext(ctx_);
    check(st, "clCreateCommandQueue", info.device_name);
  }
  host_unified_ = host_unified(dev_);
}

Runtime::Runtime(cl_context ctx, cl_command_queue queue) : ctx_(ctx), queue_(queue) {
  if (!ctx || !queue) throw Error("adopt_context: context and queue must not be null");
  cl_context qctx = nullptr;
  check(clGetCommandQueueInfo(queue, CL_QUEUE_CONTEXT, sizeof qctx, &qctx, nullptr), "clGetCommandQueueInfo");
  if (qctx != ctx) throw Error("adopt_context: the queue does not belong to the context");
  check(clGetCommandQueueInfo(queue, CL_QUEUE_DEVICE, sizeof dev_, &dev_, nullptr), "clGetCommandQueueInfo");
  cl_command_queue_properties qp = 0;
  check(clGetCommandQueueInfo(queue, CL_QUEUE_PROPERTIES, sizeof qp, &qp, nullptr), "clGetCommandQueueInfo");
  profiling_ = (qp & CL_QUEUE_PROFILING_ENABLE) != 0;
  cl_platform_id platform = nullptr;
  check(clGetDeviceInfo(dev_, CL_DEVICE_PLATFORM, sizeof platform, &platform, nullptr), "clGetDeviceInfo");
  info_ = describe(platform, dev_, -1, -1);
  const auto ps = platforms();
  for (std::size_t p = 0; p < ps.size(); ++p) {
    if (ps[p] != platform) continue;
    const auto ds = devices_of(ps[p]);
    for (std::size_t d = 0; d < ds.size(); ++d)
      if (ds[d] == dev_) info_.platform_index = static_cast<int>(p), info_.device_index = static_cast<int>(d);
  }
  check(clRetainContext(ctx_), "clRetainContext");
  check(clRetainCommandQueue(queue_), "clRetainCommandQueue");
  host_unified_ = host_unified(dev_);
}

Runtime::~Runtime() {
  if (queue_) clFinish(queue_);
  for (auto& [key, prog] : programs_) clReleaseProgram(prog);
  if (queue_) clReleaseCommandQueue(queue_);
  if (ctx_) clReleaseContext(ctx_);
}

namespace {
std::string full_options(const std::string& options) { return "-cl-std=CL1.2 " + options; }
// Key of a program built in this process (Runtime::programs_).
std::string process_key(const std::string& file, const std::string& options) { return file + '\n' + options; }
}  // namespace

Kernel Runtime::kernel(const std::string& file, const std::string& kernel_name, const std::string& options) {
  cl_program prog = program(file, options);
  cl_int st = CL_SUCCESS;
  cl_kernel k = clCreateKernel(prog, kernel_name.c_str(), &st);
  check(st, "clCreateKernel", "kernel '" + kernel_name + "' in " + file);
  return Kernel(k, kernel_name);
}

cl_program Runtime::program(const std::string& file, const std::string& options) {
  const std::string pkey = process_key(file, options);
  if (auto it = programs_.find(pkey); it != programs_.end()) return it->second;
  cl_program prog = build_program(file, kernel_source(file), options);
  programs_.emplace(pkey, prog);
  return prog;
}

std::string Runtime::program_key(const std::string& file, const std::string& source, const std::string& opts) const {
  return "lucent-program\n" + file + '\n' + opts + '\n' + info_.platform_version + '\n' + info_.device_name + '\n' +
         info_.driver_version + '\n' + source;
}

bool Runtime::program_cached(const std::string& file, const std::string& options) const {
  return programs_.count(process_key(file, options)) ||
         ProgramCache(cache_dir()).contains(program_key(file, kernel_source(file), full_options(options)));
}

cl_program Runtime::build_program(const std::string& file, const std::string& source, const std::string& options) {
  const std::string opts = full_options(options);
  const std::string key = program_key(file, source, opts);
  const ProgramCache cache(cache_dir());
  cl_int st = CL_SUCCESS;
  bool discarded = false;
  if (auto bin = cache.load(key, &discarded)) {
    const unsigned char* data = bin->data();
    const std::size_t size = bin->size();
    cl_int bst = CL_SUCCESS;
    cl_program prog = clCreateProgramWithBinary(ctx_, 1, &dev_, &size, &data, &bst, &st);
    if (st == CL_SUCCESS && bst == CL_SUCCESS &&
        clBuildProgram(prog, 1, &dev_, opts.c_str(), nullptr, nullptr) == CL_SUCCESS) {
      ++stats_.programs_from_cache;
      return prog;
    }
    if (prog) clReleaseProgram(prog);
    cache.remove(key);  // the driver refused it (e.g. a damaged binary): rebuild from source
    discarded = true;
  }
  if (discarded) ++stats_.cache_entries_discarded;

  const char* src = source.c_str();
  const std::size_t len = source.size();
  cl_program prog = clCreateProgramWithSource(ctx_, 1, &src, &len, &st);
  check(st, "clCreateProgramWithSource", file);
  st = clBuildProgram(prog, 1, &dev_, opts.c_str(), nullptr, nullptr);
  if (st != CL_SUCCESS) {
    std::size_t n = 0;
    clGetProgramBuildInfo(prog, dev_, CL_PROGRAM_BUILD_LOG, 0, nullptr, &n);
    std::string log(n, '\0');
    clGetProgramBuildInfo(prog, dev_, CL_PROGRAM_BUILD_LOG, n, log.data(), nullptr);
    while (!log.empty() && log.back() == '\0') log.pop_back();
    clReleaseProgram(prog);
    if (st == CL_BUILD_PROGRAM_FAILURE) throw BuildError(file + (options.empty() ? "" : " [" + options + "]"), log);
    check(st, "clBuildProgram", file + "\n" + log);
  }
  ++stats_.programs_built;
  std::size_t bsize = 0;
  if (clGetProgramInfo(prog, CL_PROGRAM_BINARY_SIZES, sizeof bsize, &bsize, nullptr) == CL_SUCCESS && bsize > 0) {
    std::vector<unsigned char> bin(bsize);
    unsigned char* p = bin.data();
    if (clGetProgramInfo(prog, CL_PROGRAM_BINARIES, sizeof p, &p, nullptr) == CL_SUCCESS) cache.store(key, bin);
  }
  return prog;
}

namespace {
#if defined(__unix__) || defined(__APPLE__)
// Pages of a large buffer on a device that uses host memory (CPUs: PoCL), mapped for it alone
// and unmapped when the driver deletes the buffer. A driver's own allocation of such a buffer is
// malloc's, and glibc's dynamic mmap threshold (raised to the size of the last freed chunk, up to
// 32 MiB) then puts the next one of that size on the heap, where freed arrays stay resident:
// a three-channel fit grew its heap by one entry array per channel (docs/fitting.md, memory).
struct Pages {
  void* p;
  std::size_t bytes;
};
void CL_CALLBACK unmap_pages(cl_mem, void* user) {
  auto* pages = static_cast<Pages*>(user);
  munmap(pages->p, pages->bytes);
  delete pages;
}
// nullptr where any step fails (the caller then takes the driver's allocation).
cl_mem page_backed_buffer(cl_context ctx, std::size_t bytes, cl_mem_flags flags) {
  auto pages = std::make_unique<Pages>(Pages{nullptr, bytes});
  void* p = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) return nullptr;
  pages->p = p;
  cl_int st = CL_SUCCESS;
  cl_mem m = clCreateBuffer(ctx, flags | CL_MEM_USE_HOST_PTR, bytes, p, &st);
  if (st != CL_SUCCESS) {
    munmap(p, bytes);
    return nullptr;
  }
  if (clSetMemObjectDestructorCallback(m, unmap_pages, pages.get()) != CL_SUCCESS) {
    clReleaseMemObject(m);  // never used: deleted at once
    munmap(p, bytes);
    return nullptr;
  }
  pages.release();  // unmap_pages owns it now
  return m;
}
#else
cl_mem page_backed_buffer(cl_context, std::size_t, cl_mem_flags) { return nullptr; }
#endif
}  // namespace

Buffer Runtime::alloc(std::size_t bytes, cl_mem_flags flags) {
  constexpr cl_mem_flags host_flags = CL_MEM_USE_HOST_PTR | CL_MEM_ALLOC_HOST_PTR | CL_MEM_COPY_HOST_PTR;
  if (host_unified_ && bytes >= kPageBackedBytes && !(flags & host_flags))
    if (cl_mem m = page_backed_buffer(ctx_, bytes, flags)) return Buffer(m, bytes);
  cl_int st = CL_SUCCESS;
  cl_mem m = clCreateBuffer(ctx_, flags, bytes == 0 ? 1 : bytes, nullptr, &st);
  check(st, "clCreateBuffer", std::to_string(bytes) + " bytes");
  return Buffer(m, bytes);
}

Buffer Runtime::upload(const void* data, std::size_t bytes, cl_mem_flags flags) {
  Buffer b = alloc(bytes, flags);
  if (bytes) write(b, data, bytes);
  return b;
}

void Runtime::write(const Buffer& b, const void* data, std::size_t bytes, std::size_t offset) {
  check(clEnqueueWriteBuffer(queue_, b.get(), CL_TRUE, offset, bytes, data, 0, nullptr, nullptr),
        "clEnqueueWriteBuffer", std::to_string(bytes) + " bytes");
}

void Runtime::read(const Buffer& b, void* data, std::size_t bytes, std::size_t offset) {
  check(clEnqueueReadBuffer(queue_, b.get(), CL_TRUE, offset, bytes, data, 0, nullptr, nullptr),
        "clEnqueueReadBuffer", std::to_string(bytes) + " bytes");
}

void Runtime::fill_zero(const Buffer& b) {
  const cl_uint zero = 0;
  if (b.bytes() % sizeof zero == 0 && b.bytes() > 0) {
    check(clEnqueueFillBuffer(queue_, b.get(), &zero, sizeof zero, 0, b.bytes(), 0, nullptr, nullptr),
          "clEnqueueFillBuffer");
  } else if (b.bytes() > 0) {
    const std::vector<unsigned char> z(b.bytes(), 0);
    write(b, z.data(), z.size());
  }
}

void Runtime::copy(const Buffer& src, const Buffer& dst) {
  if (src.bytes() != dst.bytes()) throw Error("Runtime::copy: buffers of different sizes");
  if (src.bytes() == 0) return;
  check(clEnqueueCopyBuffer(queue_, src.get(), dst.get(), 0, 0, src.bytes(), 0, nullptr, nullptr),
        "clEnqueueCopyBuffer", std::to_string(src.bytes()) + " bytes");
}

double Runtime::launch(const Kernel& k, Range global, Range local) {
  std::size_t g[3] = {global.x, global.y, global.z};
  const std::size_t l[3] = {local.x, local.y, local.z};
  const bool has_local = local.x != 0;
  const unsigned dims = global.dims;
  if (has_local)
    for (unsigned d = 0; d < dims; ++d) g[d] = round_up(g[d] == 0 ? 1 : g[d], l[d]);
  cl_event ev = nullptr;
  const cl_int st = clEnqueueNDRangeKernel(queue_, k.get(), dims, nullptr, g, has_local ? l : nullptr, 0, nullptr,
                                           profiling_ ? &ev : nullptr);
  check(st, "clEnqueueNDRangeKernel",
        "kernel '" + k.name() + "' global " + std::to_string(g[0]) + "x" + std::to_string(g[1]) + "x" +
            std::to_string(g[2]) + (has_local ? " local " + std::to_string(l[0]) : std::string(" local auto")));
  if (!profiling_) return 0;
  const cl_int w = clWaitForEvents(1, &ev);
  cl_ulong t0 = 0, t1 = 0;
  if (w == CL_SUCCESS) {
    clGetEventProfilingInfo(ev, CL_PROFILING_COMMAND_START, sizeof t0, &t0, nullptr);
    clGetEventProfilingInfo(ev, CL_PROFILING_COMMAND_END, sizeof t1, &t1, nullptr);
  }
  clReleaseEvent(ev);
  check(w, "clWaitForEvents", "kernel '" + k.name() + "'");
  const double s = t1 > t0 ? static_cast<double>(t1 - t0) * 1e-9 : 0.0;
  auto& t = timings_[k.name()];
  ++t.launches;
  t.seconds += s;
  return s;
}

void Runtime::finish() { check(clFinish(queue_), "clFinish"); }

}  // namespace lucent::cl
