// Malformed glTF meshes (.glb and .gltf): not glTF, truncated, missing POSITION, NaN/Inf values,
// indices out of range, no triangles, accessors and views past their buffers, counts the file
// cannot hold, forged node hierarchies, FIFOs. Read by read_gltf() and by `lucent render mesh.glb
// --model m.exr -o out.png`.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>

#include "lucent/mesh_io.hpp"
#include "lucent/model_io.hpp"
#include "malformed.hpp"
#include "render/render_support.hpp"

using namespace lucent;
using namespace lucent::test;

namespace {

std::vector<float> quad() {
  return {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
}

// A valid indexed quad with `change` applied to the builder before it is written.
GltfBuilder quad_builder(const std::function<void(GltfBuilder&, int pos, int idx)>& change = {},
                         std::vector<float> pos = quad()) {
  GltfBuilder g;
  const int p = g.positions(pos);
  const int i = g.indices(std::vector<std::uint16_t>{0, 1, 2, 0, 2, 3});
  g.primitive({{"attributes", {{"POSITION", p}}}, {"indices", i}});
  if (change) change(g, p, i);
  return g;
}

std::string gltf(const TempDir& d, GltfBuilder g) {
  return g.write(d.file("mesh.gltf"));
}
std::string glb(const TempDir& d, GltfBuilder g) {
  return g.write_glb(d.file("mesh.glb"));
}

// The CLI reads the mesh before any other work: a small model beside it.
const malformed::Reader kGltf{
    "gltf", [](const std::string& p) { read_gltf(p); },
    [](const std::string& p, const TempDir& d) {
      write_model(d.file("m.exr"), homogeneous_model(ModelKind::Ours, 6, 2, 0.25, 0.7, 1.5, 1));
      return "render '" + p + "' --model '" + d.file("m.exr") + "' -q -o '" + d.file("out.png") + "'";
    }};

std::vector<malformed::Case> file_cases() {
  return {
      {"plain text named .glb",
       [](const TempDir& d) {
         forge::write_text(d.file("a.glb"), "hello, this is not a mesh");
         return d.file("a.glb");
       },
       {"not a glTF file"}},
      {"an empty file",
       [](const TempDir& d) {
         forge::write_text(d.file("a.glb"), "");
         return d.file("a.glb");
       },
       {"empty"}},
      {"a .glb cut in half",
       [](const TempDir& d) {
         const std::string f = glb(d, quad_builder());
         forge::truncate_file(f, std::filesystem::file_size(f) / 2);
         return f;
       },
       {"header", "truncated"}},
      {"a .glb of 16 bytes",
       [](const TempDir& d) {
         const std::string f = glb(d, quad_builder());
         forge::truncate_file(f, 16);
         return f;
       },
       {"truncated binary glTF"}},
      {"broken JSON",
       [](const TempDir& d) {
         forge::write_text(d.file("a.gltf"), "{\"asset\": {\"version\": \"2.0\"");
         return d.file("a.gltf");
       },
       {"not a valid glTF 2.0 file"}},
      {"a number too large for a double in the JSON",
       [](const TempDir& d) {
         forge::write_text(d.file("a.gltf"),
                           "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [{\"scale\": [1e999, 1, 1]}]}");
         return d.file("a.gltf");
       },
       {"not a valid glTF 2.0 file"}},
      {"a FIFO given as the mesh",
       [](const TempDir& d) { return forge::make_fifo(d.file("a.glb")); },
       {"regular file"}},
      {"an external buffer that is a FIFO (was: tinygltf's ifstream would block)",
       [](const TempDir& d) {
         forge::make_fifo(d.file("data.bin"));
         forge::write_text(d.file("a.gltf"),
                           R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":48,"uri":"data.bin"}]})");
         return d.file("a.gltf");
       },
       {"data.bin", "regular files only"}},
      {"a valid mesh above LUCENT_READ_LIMIT",
       [](const TempDir& d) { return gltf(d, quad_builder()); },
       {"allowed for a glTF file"},
       "LUCENT_READ_LIMIT=256"},
  };
}

std::vector<malformed::Case> primitive_cases() {
  return {
      {"a primitive without POSITION",
       [](const TempDir& d) {
         GltfBuilder g;
         g.primitive({{"attributes", {{"NORMAL", g.positions(quad())}}}});
         return glb(d, g);
       },
       {"meshes[0].primitives[0]", "has no POSITION attribute"}},
      {"POSITION with two components",
       [](const TempDir& d) {
         return gltf(d, quad_builder([](GltfBuilder& g, int p, int) { g.j["accessors"][p]["type"] = "VEC2"; }));
       },
       {"attributes.POSITION (accessor 0)", "has 2 components per element, expected 3"}},
      {"a NaN position",
       [](const TempDir& d) {
         std::vector<float> p = quad();
         p[7] = std::numeric_limits<float>::quiet_NaN();
         return glb(d, quad_builder({}, p));
       },
       {"attributes.POSITION (accessor 0) element 2", "NaN or Inf"}},
      {"an infinite position",
       [](const TempDir& d) {
         std::vector<float> p = quad();
         p[9] = -std::numeric_limits<float>::infinity();
         return gltf(d, quad_builder({}, p));
       },
       {"element 3", "NaN or Inf"}},
      {"an index out of range",
       [](const TempDir& d) {
         GltfBuilder g;
         g.primitive({{"attributes", {{"POSITION", g.positions(quad())}}},
                      {"indices", g.indices(std::vector<std::uint32_t>{0, 1, 2, 0, 2, 4})}});
         return glb(d, g);
       },
       {"meshes[0].primitives[0].indices element 5", "index 4 out of range (4 vertices)"}},
      {"float indices",
       [](const TempDir& d) {
         return gltf(d, quad_builder([](GltfBuilder& g, int, int i) { g.j["accessors"][i]["componentType"] = 5126; }));
       },
       {".indices (accessor 1)", "must be unsigned integers"}},
      {"points only",
       [](const TempDir& d) {
         return gltf(d, quad_builder([](GltfBuilder& g, int, int) { g.j["meshes"][0]["primitives"][0]["mode"] = 0; }));
       },
       {"no triangle primitive"}},
      {"two indices: no whole triangle",
       [](const TempDir& d) {
         GltfBuilder g;
         g.primitive({{"attributes", {{"POSITION", g.positions(quad())}}},
                      {"indices", g.indices(std::vector<std::uint16_t>{0, 1})}});
         return glb(d, g);
       },
       {"the scene has no triangles"}},
      {"a scene without meshes",
       [](const TempDir& d) {
         forge::write_text(d.file("a.gltf"), R"({"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{}]})");
         return d.file("a.gltf");
       },
       {"no triangle primitive"}},
  };
}

std::vector<malformed::Case> claim_cases() {
  return {
      {"an accessor past its bufferView",
       [](const TempDir& d) {
         return glb(d, quad_builder([](GltfBuilder& g, int p, int) { g.j["accessors"][p]["count"] = 1000; }));
       },
       {"attributes.POSITION (accessor 0)", "1000 elements at stride 12 need 12000 bytes, the bufferView holds 48"}},
      {"an accessor offset past its bufferView",
       [](const TempDir& d) {
         return gltf(d, quad_builder([](GltfBuilder& g, int p, int) { g.j["accessors"][p]["byteOffset"] = 40; }));
       },
       {"accessor 0", "the bufferView holds 48"}},
      {"a bufferView past its buffer",
       [](const TempDir& d) {
         return glb(d, quad_builder([](GltfBuilder& g, int, int) { g.j["bufferViews"][1]["byteLength"] = 4000; }));
       },
       {"bufferView 1", "runs past its buffer"}},
      {"an accessor claiming 100 million elements in a 200-byte file",
       [](const TempDir& d) {
         return gltf(d, quad_builder([](GltfBuilder& g, int p, int) {
                       g.j["accessors"][p].erase("bufferView");
                       g.j["accessors"][p]["count"] = 100000000;
                     }));
       },
       {"claims 100000000 elements, more than the file can hold"}},
      {"a sparse accessor with more entries than elements",
       [](const TempDir& d) {
         return glb(d, quad_builder([](GltfBuilder& g, int p, int) {
                      const int iv = g.view(std::vector<std::uint16_t>{0, 1, 2, 3, 0, 1});
                      const int vv = g.view(std::vector<float>(18, 0.5f));
                      g.j["accessors"][p]["sparse"] = {{"count", 6},
                                                       {"indices", {{"bufferView", iv}, {"componentType", 5123}}},
                                                       {"values", {{"bufferView", vv}}}};
                    }));
       },
       {"accessor 0) sparse", "count 6 is out of range"}},
      {"a sparse index past the accessor",
       [](const TempDir& d) {
         return gltf(d, quad_builder([](GltfBuilder& g, int p, int) {
                       const int iv = g.view(std::vector<std::uint16_t>{9});
                       const int vv = g.view(std::vector<float>(3, 0.5f));
                       g.j["accessors"][p]["sparse"] = {{"count", 1},
                                                        {"indices", {{"bufferView", iv}, {"componentType", 5123}}},
                                                        {"values", {{"bufferView", vv}}}};
                     }));
       },
       {"sparse.indices element 0", "index 9 out of range"}},
  };
}

std::vector<malformed::Case> node_cases() {
  return {
      {"a node naming a missing mesh",
       [](const TempDir& d) {
         return glb(d, quad_builder([](GltfBuilder& g, int, int) { g.j["nodes"][0]["mesh"] = 7; }));
       },
       {"nodes[0].mesh", "mesh 7 does not exist"}},
      {"a node hierarchy with a cycle",
       [](const TempDir& d) {
         return gltf(d, quad_builder([](GltfBuilder& g, int, int) {
                       g.j["nodes"][0]["children"] = {1};
                       g.j["nodes"][1] = {{"children", {0}}};
                     }));
       },
       {"node hierarchy has a cycle"}},
      {"24 nodes each naming the next twice: 2^24 instances (was: a hang)",
       [](const TempDir& d) {
         return glb(d, quad_builder([](GltfBuilder& g, int, int) {
                      for (int n = 0; n < 24; ++n) g.j["nodes"][n]["children"] = {n + 1, n + 1};
                      g.j["nodes"][24] = {{"mesh", 0}};
                    }));
       },
       {"the scene instances more than 65536 nodes"}},
      {"a scene naming a missing node",
       [](const TempDir& d) {
         return gltf(d, quad_builder([](GltfBuilder& g, int, int) { g.j["scenes"][0]["nodes"] = {3}; }));
       },
       {"node 3 does not exist"}},
  };
}

}  // namespace

TEST_CASE("malformed: glTF files", "[malformed][render]") {
  malformed::run(kGltf, file_cases());
}

TEST_CASE("malformed: glTF primitives", "[malformed][render]") {
  malformed::run(kGltf, primitive_cases());
}

TEST_CASE("malformed: glTF claims past the file", "[malformed][render]") {
  malformed::run(kGltf, claim_cases());
}

TEST_CASE("malformed: glTF node hierarchies", "[malformed][render]") {
  malformed::run(kGltf, node_cases());
}

// Regression: tinygltf's second search path for external buffers is the working directory, so a
// .gltf whose buffer is missing beside it read a same-named file from wherever the command ran.
TEST_CASE("malformed: a glTF buffer missing beside the file is not taken from the working directory",
          "[malformed][render]") {
  TempDir d;
  const std::string name = "lucent-cwd-buffer-" + std::to_string(::getpid()) + ".bin";
  const std::filesystem::path stray = std::filesystem::current_path() / name;
  {
    std::ofstream f(stray, std::ios::binary);
    const std::vector<float> q = {0, 0, 0, 1, 0, 0, 1, 1, 0};
    f.write(reinterpret_cast<const char*>(q.data()), std::streamsize(q.size() * sizeof(float)));
  }
  forge::write_text(d.file("a.gltf"),
                    R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":36,"uri":")" + name +
                        R"("}],"bufferViews":[{"buffer":0,"byteLength":36}],)"
                        R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3",)"
                        R"("min":[0,0,0],"max":[1,1,0]}],"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],)"
                        R"("nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0})");
  std::string what;
  try {
    read_gltf(d.file("a.gltf"));
  } catch (const InputError& e) {
    what = e.what();
  }
  std::filesystem::remove(stray);
  INFO(what);
  CHECK(what.find(d.file("a.gltf")) != std::string::npos);
  CHECK(what.find(name) != std::string::npos);
  // The same file beside the .gltf is read.
  std::filesystem::copy_file(d.file("a.gltf"), d.file("b.gltf"));
  {
    std::ofstream f(d.file(name), std::ios::binary);
    const std::vector<float> q = {0, 0, 0, 1, 0, 0, 1, 1, 0};
    f.write(reinterpret_cast<const char*>(q.data()), std::streamsize(q.size() * sizeof(float)));
  }
  CHECK(read_gltf(d.file("b.gltf")).triangles.size() == 1);
}
