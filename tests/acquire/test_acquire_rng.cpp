// The photon random streams: kernels/rng.h (as the trace kernel seeds and draws them) against its
// C++ twin src/acquire/rng.hpp, bit for bit, at the lane widths the host uses.
#include <catch2/catch.hpp>
#include <cstdint>
#include <set>
#include <vector>

#include "acquire/rng.hpp"
#include "cl/runtime.hpp"
#include "support.hpp"

using namespace lucent;

TEST_CASE("acquire: rng kernel streams equal the C++ twin", "[acquire][rng]") {
  cl::Runtime& rt = *test::context().runtime();
  const unsigned count = 37, n = 9;  // not a multiple of the lane width: the tail is guarded
  std::vector<cl_ulong> keys(count), photons(count);
  for (unsigned i = 0; i < count; ++i) {
    keys[i] = mc::rng_point_key(1000 + i / 5, i * 7919u, i % 3);
    photons[i] = (i % 4 == 0) ? 0 : (0x9E3779B9ULL * i) >> (i % 13);
  }
  const cl::Buffer kb = rt.upload(keys), pb = rt.upload(photons), ob = rt.alloc(sizeof(cl_uint) * count * n);
  for (int lanes : {4, 8}) {
    INFO("LANES " << lanes);
    rt.fill_zero(ob);
    cl::Kernel k = rt.kernel("acquire.cl", "rng_probe", "-DLANES=" + std::to_string(lanes));
    k.args(kb, pb, ob, static_cast<cl_uint>(n), static_cast<cl_uint>(count));
    rt.launch(k, cl::Range((count + lanes - 1) / lanes), cl::Range(1));
    std::vector<cl_uint> out(count * n);
    rt.read(ob, out);
    for (unsigned i = 0; i < count; ++i) {
      mc::Xoshiro128ss r(keys[i], photons[i]);
      for (unsigned j = 0; j < n; ++j) REQUIRE(out[i * n + j] == r.next());
    }
  }
}

TEST_CASE("acquire: photon streams are distinct and uniform", "[acquire][rng]") {
  // Neighbouring keys must not give the same stream; the mean of 2^16 uniforms is 1/2 within
  // 5 standard errors (1 / sqrt(12 * 2^16)).
  std::set<std::uint32_t> first;
  double sum = 0;
  const int streams = 256, draws = 256;
  for (int p = 0; p < streams; ++p) {
    mc::Xoshiro128ss r(mc::rng_point_key(1, static_cast<std::uint64_t>(p / 3), static_cast<std::uint32_t>(p % 3)), 0);
    first.insert(r.next());
    for (int j = 1; j < draws; ++j) sum += r.uniform();
  }
  CHECK(first.size() == static_cast<std::size_t>(streams));
  const double m = sum / (streams * (draws - 1.0)), se = 1 / std::sqrt(12.0 * streams * (draws - 1.0));
  CHECK(std::fabs(m - 0.5) < 5 * se);
}
