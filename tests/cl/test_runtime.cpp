// Tests of the OpenCL runtime layer: device selection, the program cache, kernel sources,
// error reporting and the rounded-up launch path. They need a real OpenCL device (PoCL in CI).
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>

#include <unistd.h>

#include "cl/program_cache.hpp"
#include "cl/runtime.hpp"
#include "lucent/bench.hpp"
#include "lucent/cl_interop.hpp"
#include "support.hpp"

using namespace lucent;

namespace {
/// Sets an environment variable for the scope, restoring the old value after.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() { old_ ? setenv(name_, old_->c_str(), 1) : unsetenv(name_); }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

std::vector<std::filesystem::path> cache_files(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> v;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".clbin") v.push_back(e.path());
  return v;
}

std::vector<float> run_saxpy(cl::Runtime& rt, int n, std::size_t local) {
  std::vector<float> x(n), y(n);
  for (int i = 0; i < n; ++i) x[i] = static_cast<float>(i), y[i] = 1.0f;
  cl::Buffer bx = rt.upload(x), by = rt.upload(y);
  cl::Kernel k = rt.kernel("peak.cl", "saxpy", "-DVEC=1 -DCHAINS=1");
  k.args(2.0f, bx, by, n);
  rt.launch(k, static_cast<std::size_t>(n), local);
  rt.read(by, y);
  return y;
}
}  // namespace

TEST_CASE("cl: a device exists and is selectable by type, index and name substring") {
  const auto devices = list_devices();
  REQUIRE_FALSE(devices.empty());
  const auto& d0 = devices.front();
  CHECK(select_device("0").device_name == d0.device_name);
  CHECK(select_device(std::to_string(d0.platform_index) + ":" + std::to_string(d0.device_index)).device_name ==
        d0.device_name);
  CHECK(select_device(d0.type).type == d0.type);
  // Case-insensitive substring of "platform device".
  std::string sub = d0.device_name.substr(0, std::min<std::size_t>(6, d0.device_name.size()));
  for (auto& c : sub) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  CHECK(select_device(sub).device_name == d0.device_name);
}

TEST_CASE("cl: a selector that matches nothing lists the available devices") {
  const auto devices = list_devices();
  REQUIRE_FALSE(devices.empty());
  try {
    select_device("no-such-device-xyz");
    FAIL("select_device did not throw");
  } catch (const Error& e) {
    const std::string msg = e.what();
    CHECK_THAT(msg, Catch::Contains("no-such-device-xyz"));
    CHECK_THAT(msg, Catch::Contains(devices.front().device_name));
  }
  CHECK_THROWS_AS(select_device("7:99"), Error);
}

TEST_CASE("cl: program cache misses, then hits without compiling") {
  test::TempDir dir;
  ScopedEnv env("LUCENT_CACHE_DIR", dir.path().string());
  const DeviceInfo info = test::context().device();
  {
    cl::Runtime rt(info, false);
    CHECK(run_saxpy(rt, 100, 64)[10] == 21.0f);
    CHECK(rt.stats().programs_built == 1);
    CHECK(rt.stats().programs_from_cache == 0);
    // A second kernel from the same program and options does not build again.
    cl::Kernel again = rt.kernel("peak.cl", "saxpy", "-DVEC=1 -DCHAINS=1");
    CHECK(rt.stats().programs_built == 1);
  }
  REQUIRE(cache_files(dir.path()).size() == 1);
  cl::Runtime rt2(info, false);
  CHECK(run_saxpy(rt2, 100, 64)[10] == 21.0f);
  CHECK(rt2.stats().programs_built == 0);
  CHECK(rt2.stats().programs_from_cache == 1);
  // Different build options are a different entry.
  rt2.kernel("peak.cl", "saxpy", "-DVEC=4 -DCHAINS=1");
  CHECK(rt2.stats().programs_built == 1);
  CHECK(cache_files(dir.path()).size() == 2);
}

TEST_CASE("cl: a corrupt or truncated cache entry is discarded and rebuilt") {
  test::TempDir dir;
  ScopedEnv env("LUCENT_CACHE_DIR", dir.path().string());
  const DeviceInfo info = test::context().device();
  { cl::Runtime rt(info, false); run_saxpy(rt, 10, 8); }
  const auto files = cache_files(dir.path());
  REQUIRE(files.size() == 1);
  SECTION("truncated") { std::filesystem::resize_file(files[0], std::filesystem::file_size(files[0]) / 2); }
  SECTION("flipped byte in the binary") {
    std::fstream f(files[0], std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(-10, std::ios::end);
    f.put('\x5a');
  }
  SECTION("garbage") { std::ofstream(files[0], std::ios::binary | std::ios::trunc) << "not a program"; }
  cl::Runtime rt(info, false);
  CHECK(run_saxpy(rt, 10, 8)[3] == 7.0f);
  CHECK(rt.stats().cache_entries_discarded == 1);
  CHECK(rt.stats().programs_built == 1);
  // The rebuilt entry is good again.
  cl::Runtime rt3(info, false);
  run_saxpy(rt3, 10, 8);
  CHECK(rt3.stats().programs_from_cache == 1);
}

TEST_CASE("cl: a broken kernel's error carries the compiler log") {
  test::TempDir dir;
  ScopedEnv env("LUCENT_KERNEL_DIR", dir.path().string());
  std::ofstream(dir.file("broken.cl")) << "__kernel void k(__global float* x) { x[0] = undeclared_thing; }\n";
  cl::Runtime rt(test::context().device(), false);
  try {
    rt.kernel("broken.cl", "k");
    FAIL("building a broken kernel did not throw");
  } catch (const BuildError& e) {
    CHECK_THAT(e.log(), Catch::Contains("undeclared_thing"));
    CHECK_THAT(std::string(e.what()), Catch::Contains("broken.cl"));
  }
}

TEST_CASE("cl: a file missing from LUCENT_KERNEL_DIR is a clear error") {
  test::TempDir dir;
  ScopedEnv env("LUCENT_KERNEL_DIR", dir.path().string());
  cl::Runtime rt(test::context().device(), false);
  try {
    rt.kernel("peak.cl", "saxpy");
    FAIL("no error for a missing kernel file");
  } catch (const InputError& e) {
    CHECK_THAT(std::string(e.what()), Catch::Contains("peak.cl") && Catch::Contains("LUCENT_KERNEL_DIR"));
  }
}

TEST_CASE("cl: LUCENT_KERNEL_DIR sources replace the embedded ones, includes resolved") {
  test::TempDir dir;
  ScopedEnv env("LUCENT_KERNEL_DIR", dir.path().string());
  std::ofstream(dir.file("twice.h")) << "inline float twice(float v) { return 2.0f * v; }\n";
  std::ofstream(dir.file("dev.cl")) << "#include \"twice.h\"\n#include \"twice.h\"\n"
                                       "__kernel void k(__global float* x) { x[0] = twice(x[0]); }\n";
  cl::Runtime rt(test::context().device(), false);
  std::vector<float> v = {21.0f};
  cl::Buffer b = rt.upload(v);
  cl::Kernel k = rt.kernel("dev.cl", "k");
  k.args(b);
  rt.launch(k, 1);
  rt.read(b, v);
  CHECK(v[0] == 42.0f);
}

TEST_CASE("cl: a global size that is not a multiple of the work-group size is rounded and guarded") {
  cl::Runtime& rt = *test::context().runtime();
  for (int n : {1, 63, 100, 1000, 4097}) {
    const auto y = run_saxpy(rt, n, 64);
    bool ok = true;
    for (int i = 0; i < n; ++i) ok = ok && y[i] == 2.0f * static_cast<float>(i) + 1.0f;
    CHECK(ok);
  }
}

TEST_CASE("cl: failing calls name the call and the CL error") {
  cl::Runtime& rt = *test::context().runtime();
  try {
    rt.kernel("peak.cl", "no_such_kernel", "-DVEC=1 -DCHAINS=1");
    FAIL("no error for a missing kernel name");
  } catch (const ClError& e) {
    CHECK(e.call() == "clCreateKernel");
    CHECK(e.code() == CL_INVALID_KERNEL_NAME);
    CHECK_THAT(std::string(e.what()), Catch::Contains("CL_INVALID_KERNEL_NAME") && Catch::Contains("no_such_kernel"));
  }
  CHECK(cl_error_name(-54) == "CL_INVALID_WORK_GROUP_SIZE");
  CHECK(cl_error_name(12345) == "CL_UNKNOWN_ERROR(12345)");
}

TEST_CASE("cl: profiling launches report device time per kernel name") {
  Context ctx = Context::open({"", true});
  auto& rt = *ctx.runtime();
  REQUIRE(rt.profiling());
  run_saxpy(rt, 1 << 16, 64);
  REQUIRE(rt.timings().count("saxpy") == 1);
  CHECK(rt.timings().at("saxpy").launches == 1);
  CHECK(rt.timings().at("saxpy").seconds > 0);
}

TEST_CASE("cl: an embedder's context and queue can be adopted") {
  Context& own = test::context();
  Context adopted = adopt_context(native_context(own), native_queue(own));
  CHECK(adopted.device().device_name == own.device().device_name);
  CHECK(native_device(adopted) == native_device(own));
  const auto y = device_saxpy(adopted, 3.0f, {1, 2, 3}, {1, 1, 1});
  CHECK(y == std::vector<float>{4, 7, 10});
  CHECK_THROWS_AS(adopt_context(nullptr, nullptr), Error);
}

TEST_CASE("cl: measure_peak reports positive throughput and bandwidth") {
  const PeakResult r = measure_peak(test::context(), 1, true);
  CHECK(r.fma_gflops > 0.1);
  CHECK(r.copy_gbps > 0.01);
  CHECK(r.variants.size() == 4);
}

TEST_CASE("cl: cache key hash is stable FNV-1a") {
  CHECK(cl::fnv1a64("", 0) == 14695981039346656037ull);
  CHECK(cl::fnv1a64("a", 1) == 0xaf63dc4c8601ec8cull);
}

namespace {
// Resident memory of this process, in bytes (Linux); 0 where /proc is missing.
std::size_t resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  std::size_t pages = 0, resident = 0;
  if (!(statm >> pages >> resident)) return 0;
  return resident * std::size_t(sysconf(_SC_PAGESIZE));
}
}  // namespace

TEST_CASE("cl: large buffers work and their memory leaves the process when they are freed") {
  cl::Runtime& rt = *test::context().runtime();
  // A kernel on buffers past the page-backed size (CPU devices: pages mapped for the buffer).
  const int n = int(cl::Runtime::kPageBackedBytes / sizeof(float)) + 1000;
  const auto y = run_saxpy(rt, n, 64);
  bool ok = true;
  for (int i = 0; i < n; i += 997) ok = ok && y[std::size_t(i)] == 2.0f * float(i) + 1.0f;
  CHECK(ok);
  CHECK(y.back() == 2.0f * float(n - 1) + 1.0f);
  // Regression (a three-channel fit grew by one entry array per channel): entry-array-sized
  // buffers allocated, filled and freed in turn must not stay resident. With the driver's malloc,
  // glibc's dynamic mmap threshold put the second one on the heap, where it stayed after free.
  const std::size_t bytes = std::size_t(24) << 20;
  const std::size_t before = resident_bytes();
  if (before == 0) return;  // no /proc: nothing to measure
  for (int round = 0; round < 3; ++round) {
    cl::Buffer b = rt.alloc(bytes);
    rt.fill_zero(b);  // touches every page
    rt.finish();
  }
  const std::size_t after = resident_bytes();
  INFO("resident before " << before << " after " << after << " bytes");
  if (rt.info().type == "cpu") CHECK(after < before + bytes / 2);
}

TEST_CASE("cl: copy duplicates a buffer on the device and refuses buffers of different sizes") {
  cl::Runtime& rt = *test::context().runtime();
  // Both sides of the page-backed size: driver-allocated and page-backed buffers.
  for (std::size_t n : {std::size_t(1000), cl::Runtime::kPageBackedBytes / sizeof(float) + 3}) {
    std::vector<float> v(n);
    for (std::size_t i = 0; i < n; ++i) v[i] = float(i % 4099) * 0.5f - 7.0f;
    const cl::Buffer src = rt.upload(v);
    const cl::Buffer dst = rt.alloc(n * sizeof(float));
    rt.copy(src, dst);
    std::vector<float> back(n, 0.0f);
    rt.read(dst, back);
    CHECK(back == v);
  }
  const cl::Buffer a = rt.alloc(64), b = rt.alloc(128);
  CHECK_THROWS_AS(rt.copy(a, b), Error);
}
