// glTF 2.0 meshes through tinygltf (PLATFORM.md: check the mode, strides from ByteStride(), u8/u16/
// u32 indices, sparse accessors): every triangle primitive of the default scene, with node
// transforms, into one Mesh; and the writer of lit meshes with COLOR_0. Every accessor is bounds-
// checked here before it is read, so a malformed file is an InputError naming the place.
#include <sys/stat.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "io/input_file.hpp"
#include "io/limits.hpp"
#include "lucent/error.hpp"
#include "lucent/mesh_io.hpp"

namespace lucent {

namespace {

using Mat4 = std::array<double, 16>;  // column-major, like glTF

Mat4 identity() {
  return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
}

Mat4 mul(const Mat4& a, const Mat4& b) {
  Mat4 r{};
  for (int c = 0; c < 4; ++c)
    for (int rr = 0; rr < 4; ++rr) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += a[k * 4 + rr] * b[c * 4 + k];
      r[c * 4 + rr] = s;
    }
  return r;
}

// Local transform of a node: its matrix, or translation * rotation * scale.
Mat4 local_transform(const tinygltf::Node& n, const std::string& file, int index) {
  const std::string where = "nodes[" + std::to_string(index) + "]";
  auto finite = [&](const std::vector<double>& v, const char* what) {
    for (double x : v)
      if (!std::isfinite(x)) throw InputError(file, where + "." + what, "holds NaN or Inf");
  };
  finite(n.matrix, "matrix");
  finite(n.translation, "translation");
  finite(n.rotation, "rotation");
  finite(n.scale, "scale");
  if (n.matrix.size() == 16) {
    Mat4 m;
    std::copy(n.matrix.begin(), n.matrix.end(), m.begin());
    return m;
  }
  Mat4 t = identity(), r = identity(), s = identity();
  if (n.translation.size() == 3) t[12] = n.translation[0], t[13] = n.translation[1], t[14] = n.translation[2];
  if (n.scale.size() == 3) s[0] = n.scale[0], s[5] = n.scale[1], s[10] = n.scale[2];
  if (n.rotation.size() == 4) {
    double x = n.rotation[0], y = n.rotation[1], z = n.rotation[2], w = n.rotation[3];
    const double l = std::sqrt(x * x + y * y + z * z + w * w);
    if (l > 0) x /= l, y /= l, z /= l, w /= l;
    r = {1 - 2 * (y * y + z * z),
         2 * (x * y + z * w),
         2 * (x * z - y * w),
         0,
         2 * (x * y - z * w),
         1 - 2 * (x * x + z * z),
         2 * (y * z + x * w),
         0,
         2 * (x * z + y * w),
         2 * (y * z - x * w),
         1 - 2 * (x * x + y * y),
         0,
         0,
         0,
         0,
         1};
  }
  return mul(t, mul(r, s));
}

int component_bytes(int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    default:
      return 0;
  }
}

// One component at p, as a double; normalized integers map to [0, 1] / [-1, 1] (glTF 3.11).
double component(const unsigned char* p, int type, bool normalized) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float f;
      std::memcpy(&f, p, 4);
      return f;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const auto v = static_cast<signed char>(p[0]);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_INT: {
      std::int32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    default:
      return 0;
  }
}

class Reader {
 public:
  Reader(const tinygltf::Model& m, const std::string& file) : m_(m), file_(file) {
    for (const auto& b : m.buffers) total_bytes_ += b.data.size();
  }

  // The bytes of bufferView `bv` after checking it lies inside its buffer.
  const unsigned char* view(int bv, const std::string& where, std::size_t* length) const {
    if (bv < 0 || bv >= int(m_.bufferViews.size()))
      throw InputError(file_, where, "bufferView " + std::to_string(bv) + " does not exist");
    const auto& v = m_.bufferViews[bv];
    if (v.buffer < 0 || v.buffer >= int(m_.buffers.size()))
      throw InputError(file_, where, "bufferView " + std::to_string(bv) + " names a missing buffer");
    const auto& b = m_.buffers[v.buffer];
    if (v.byteOffset > b.data.size() || v.byteLength > b.data.size() - v.byteOffset)
      throw InputError(file_, where,
                       "bufferView " + std::to_string(bv) + " (offset " + std::to_string(v.byteOffset) + ", length " +
                           std::to_string(v.byteLength) + ") runs past its buffer of " + std::to_string(b.data.size()) +
                           " bytes (truncated file?)");
    *length = v.byteLength;
    return b.data.data() + v.byteOffset;
  }

  // Accessor `index` as count x `components` doubles. `integer_only` for indices.
  std::vector<double> read(int index, int components, const std::string& where, bool integer_only = false) const {
    const std::string at = where + " (accessor " + std::to_string(index) + ")";
    if (index < 0 || index >= int(m_.accessors.size())) throw InputError(file_, at, "accessor does not exist");
    const auto& a = m_.accessors[index];
    const int nc = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type));
    const int cb = component_bytes(a.componentType);
    if (nc != components)
      throw InputError(file_, at,
                       "has " + std::to_string(nc) + " components per element, expected " + std::to_string(components));
    if (cb == 0) throw InputError(file_, at, "unsupported component type " + std::to_string(a.componentType));
    if (integer_only && (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT))
      throw InputError(file_, at, "indices must be unsigned integers, not floats");
    if (a.count == 0) throw InputError(file_, at, "has no elements");
    // A claim no file of this size can back (sparse accessors without a view are zero-filled).
    if (a.count > 16 * total_bytes_ + 4096 || a.count > (std::size_t(1) << 28))
      throw InputError(file_, at, "claims " + std::to_string(a.count) + " elements, more than the file can hold");
    // Each element is read as doubles, and later kept as a mesh: the claim against the read limit.
    io::check_memory_claim(file_, at, "an accessor of " + std::to_string(a.count) + " elements",
                           io::sat_mul(a.count, std::uint64_t(components) * 8), io::effective_limit(0));
    std::vector<double> out(a.count * std::size_t(components), 0.0);
    const std::size_t elem = std::size_t(cb) * nc;
    if (a.bufferView >= 0) {
      std::size_t len = 0;
      const unsigned char* base = view(a.bufferView, at, &len);
      const int stride = a.ByteStride(m_.bufferViews[a.bufferView]);
      if (stride <= 0) throw InputError(file_, at, "invalid byte stride");
      const std::size_t need = a.byteOffset + std::size_t(stride) * (a.count - 1) + elem;
      if (a.byteOffset > len || need > len)
        throw InputError(file_, at,
                         std::to_string(a.count) + " elements at stride " + std::to_string(stride) + " need " +
                             std::to_string(need) + " bytes, the bufferView holds " + std::to_string(len));
      for (std::size_t e = 0; e < a.count; ++e)
        for (int c = 0; c < nc; ++c)
          out[e * nc + c] =
              component(base + a.byteOffset + e * stride + std::size_t(c) * cb, a.componentType, a.normalized);
    }
    if (a.sparse.isSparse) apply_sparse(a, nc, cb, at, out);
    for (std::size_t n = 0; n < out.size(); ++n)
      if (!std::isfinite(out[n]))
        throw InputError(file_, at + " element " + std::to_string(n / nc), "value is NaN or Inf");
    return out;
  }

 private:
  void apply_sparse(const tinygltf::Accessor& a, int nc, int cb, const std::string& at,
                    std::vector<double>& out) const {
    const auto& sp = a.sparse;
    if (sp.count <= 0 || std::size_t(sp.count) > a.count)
      throw InputError(file_, at + " sparse", "count " + std::to_string(sp.count) + " is out of range");
    const int ib = component_bytes(sp.indices.componentType);
    if (ib == 0 || sp.indices.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT)
      throw InputError(file_, at + " sparse.indices", "unsupported component type");
    std::size_t ilen = 0, vlen = 0;
    const unsigned char* ip = view(sp.indices.bufferView, at + " sparse.indices", &ilen);
    const unsigned char* vp = view(sp.values.bufferView, at + " sparse.values", &vlen);
    const std::size_t n = std::size_t(sp.count), elem = std::size_t(cb) * nc;
    if (std::size_t(std::max(0, sp.indices.byteOffset)) + n * ib > ilen || sp.indices.byteOffset < 0)
      throw InputError(file_, at + " sparse.indices", "run past their bufferView");
    if (std::size_t(std::max(0, sp.values.byteOffset)) + n * elem > vlen || sp.values.byteOffset < 0)
      throw InputError(file_, at + " sparse.values", "run past their bufferView");
    ip += sp.indices.byteOffset;
    vp += sp.values.byteOffset;
    for (std::size_t s = 0; s < n; ++s) {
      const double target = component(ip + s * ib, sp.indices.componentType, false);
      if (!(target >= 0) || target >= double(a.count))
        throw InputError(file_, at + " sparse.indices element " + std::to_string(s),
                         "index " + std::to_string(std::int64_t(target)) + " out of range");
      for (int c = 0; c < nc; ++c)
        out[std::size_t(target) * nc + c] =
            component(vp + s * elem + std::size_t(c) * cb, a.componentType, a.normalized);
    }
  }

  const tinygltf::Model& m_;
  const std::string& file_;
  std::size_t total_bytes_ = 0;
};

// Triangle list of one primitive (TRIANGLES, TRIANGLE_STRIP or TRIANGLE_FAN).
std::vector<std::array<std::uint32_t, 3>> triangles_of(int mode, const std::vector<std::uint32_t>& idx) {
  std::vector<std::array<std::uint32_t, 3>> t;
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    for (std::size_t i = 0; i + 2 < idx.size(); i += 3) t.push_back({idx[i], idx[i + 1], idx[i + 2]});
  } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    for (std::size_t i = 0; i + 2 < idx.size(); ++i)
      t.push_back(i % 2 ? std::array<std::uint32_t, 3>{idx[i + 1], idx[i], idx[i + 2]}
                        : std::array<std::uint32_t, 3>{idx[i], idx[i + 1], idx[i + 2]});
  } else {  // fan
    for (std::size_t i = 1; i + 1 < idx.size(); ++i) t.push_back({idx[0], idx[i], idx[i + 1]});
  }
  return t;
}

struct Part {
  Mesh mesh;
  bool normals = false, uvs = false;
};

Part read_primitive(const Reader& rd, const tinygltf::Model& m, int mesh_index, int prim_index, const Mat4& world,
                    const std::string& file) {
  const auto& p = m.meshes[mesh_index].primitives[prim_index];
  const std::string where = "meshes[" + std::to_string(mesh_index) + "].primitives[" + std::to_string(prim_index) + "]";
  const auto pos_it = p.attributes.find("POSITION");
  if (pos_it == p.attributes.end()) throw InputError(file, where, "has no POSITION attribute");
  const std::vector<double> pos = rd.read(pos_it->second, 3, where + ".attributes.POSITION");
  const std::size_t n = pos.size() / 3;
  Part part;
  std::vector<double> nrm, uv;
  if (auto it = p.attributes.find("NORMAL"); it != p.attributes.end()) {
    nrm = rd.read(it->second, 3, where + ".attributes.NORMAL");
    part.normals = true;
  }
  if (auto it = p.attributes.find("TEXCOORD_0"); it != p.attributes.end()) {
    uv = rd.read(it->second, 2, where + ".attributes.TEXCOORD_0");
    part.uvs = true;
  }
  if ((!nrm.empty() && nrm.size() / 3 != n) || (!uv.empty() && uv.size() / 2 != n))
    throw InputError(file, where, "attributes have different element counts");
  std::vector<std::uint32_t> idx;
  if (p.indices >= 0) {
    const std::vector<double> raw = rd.read(p.indices, 1, where + ".indices", true);
    idx.resize(raw.size());
    for (std::size_t k = 0; k < raw.size(); ++k) {
      if (raw[k] < 0 || raw[k] >= double(n))
        throw InputError(
            file, where + ".indices element " + std::to_string(k),
            "index " + std::to_string(std::int64_t(raw[k])) + " out of range (" + std::to_string(n) + " vertices)");
      idx[k] = std::uint32_t(raw[k]);
    }
  } else {
    idx.resize(n);
    for (std::size_t k = 0; k < n; ++k) idx[k] = std::uint32_t(k);
  }
  const int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
  part.mesh.triangles = triangles_of(mode, idx);
  // Normals transform by the inverse transpose of the linear part; a mirror flips the winding.
  const double a = world[0], b = world[4], c = world[8], d = world[1], e = world[5], f = world[9], g = world[2],
               h = world[6], i = world[10];
  const double det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
  const std::array<double, 9> cof = {e * i - f * h,    -(d * i - f * g), d * h - e * g,
                                     -(b * i - c * h), a * i - c * g,    -(a * h - b * g),
                                     b * f - c * e,    -(a * f - c * d), a * e - b * d};
  part.mesh.positions.resize(n);
  for (std::size_t v = 0; v < n; ++v) {
    const double x = pos[3 * v], y = pos[3 * v + 1], z = pos[3 * v + 2];
    part.mesh.positions[v] = {float(world[0] * x + world[4] * y + world[8] * z + world[12]),
                              float(world[1] * x + world[5] * y + world[9] * z + world[13]),
                              float(world[2] * x + world[6] * y + world[10] * z + world[14])};
  }
  if (!nrm.empty()) {
    part.mesh.normals.resize(n);
    for (std::size_t v = 0; v < n; ++v) {
      const double x = nrm[3 * v], y = nrm[3 * v + 1], z = nrm[3 * v + 2];
      // Cofactor matrix = det * inverse transpose: the sign of det keeps normals pointing out.
      double nx = cof[0] * x + cof[1] * y + cof[2] * z, ny = cof[3] * x + cof[4] * y + cof[5] * z,
             nz = cof[6] * x + cof[7] * y + cof[8] * z;
      if (det < 0) nx = -nx, ny = -ny, nz = -nz;
      part.mesh.normals[v] = {float(nx), float(ny), float(nz)};
    }
  }
  if (det < 0)
    for (auto& t : part.mesh.triangles) std::swap(t[1], t[2]);
  if (!uv.empty()) {
    part.mesh.uvs.resize(n);
    for (std::size_t v = 0; v < n; ++v) part.mesh.uvs[v] = {float(uv[2 * v]), float(uv[2 * v + 1])};
  }
  return part;
}

bool no_images(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;  // the renderer needs geometry only; textures are not decoded
}

// External buffers (a .gltf's "uri": "mesh.bin") are read like every input: regular files only
// (a FIFO would block tinygltf's ifstream forever), bounded by the read limit.
bool read_external(std::vector<unsigned char>* out, std::string* err, const std::string& path, void*) {
  try {
    const std::string bytes = io::read_regular_file(path, "a glTF buffer", io::effective_limit(0));
    out->assign(bytes.begin(), bytes.end());
    return true;
  } catch (const InputError& e) {
    if (err) *err += std::string(e.what()) + "\n";
    return false;
  }
}

// tinygltf looks for an external buffer in the .gltf's folder and then in the working directory
// ("." is its second search path): a file that only happens to be there under the same name is
// not this mesh's data. Only paths that tinygltf formed from the .gltf's folder may exist.
struct ExternalBase {
  std::string prefix;  // the .gltf's folder with a trailing '/', or "" beside the working directory
};

bool external_exists(const std::string& path, void* user) {
  const auto* base = static_cast<const ExternalBase*>(user);
  if (base && path.compare(0, base->prefix.size(), base->prefix) != 0) return false;
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;  // read_external() says why a FIFO or folder is refused
}

std::string no_expansion(const std::string& path, void*) {
  return path;
}

tinygltf::Model load(const std::string& path, std::vector<std::string>& warnings) {
  const std::string bytes = io::read_regular_file(path, "a glTF file", io::effective_limit(0));
  if (bytes.empty()) throw InputError(path, "", "the file is empty");
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(no_images, nullptr);
  const std::string base = std::filesystem::path(path).parent_path().string();
  ExternalBase external{base.empty() || base.back() == '/' ? base : base + "/"};
  loader.SetFsCallbacks({external_exists, no_expansion, read_external, tinygltf::WriteWholeFile, &external});
  tinygltf::Model model;
  std::string err, warn;
  bool ok = false;
  if (bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0) {
    if (bytes.size() < 20)
      throw InputError(path, "header", "truncated binary glTF (" + std::to_string(bytes.size()) + " bytes)");
    std::uint32_t length = 0;
    std::memcpy(&length, bytes.data() + 8, 4);
    if (length > bytes.size())
      throw InputError(path, "header",
                       "truncated: the header says " + std::to_string(length) + " bytes, the file has " +
                           std::to_string(bytes.size()));
    if (bytes.size() > 0xffffffffu) throw InputError(path, "header", "a binary glTF file holds at most 4 GiB");
    ok = loader.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                     static_cast<unsigned>(bytes.size()), base);
  } else {
    const auto first = bytes.find_first_not_of(" \t\r\n");
    if (first == std::string::npos || bytes[first] != '{')
      throw InputError(path, "", "not a glTF file (neither binary glTF nor JSON)");
    ok = loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(), static_cast<unsigned>(bytes.size()), base);
  }
  if (!warn.empty()) warnings.push_back("tinygltf: " + warn);
  if (!ok) {
    while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
    throw InputError(path, "", "not a valid glTF 2.0 file: " + (err.empty() ? std::string("unknown error") : err));
  }
  return model;
}

// The default scene's node tree, depth first, collecting every triangle primitive with its world
// transform. glTF asks for a tree (a node has one parent), but a forged file can name a node as the
// child of many: the walk is bounded in nodes visited and in memory, so a hierarchy that instances
// a mesh 2^256 times is an InputError, not a hang.
struct SceneWalk {
  static constexpr std::size_t kMaxVisits = 1 << 16;
  const tinygltf::Model& model;
  const Reader& rd;
  const std::string& path;
  GltfReadReport& rep;
  std::vector<Part> parts;
  std::set<int> on_path;
  std::size_t visits = 0;
  std::uint64_t bytes = 0;

  void visit(int n, const Mat4& parent, int depth) {
    const std::string where = "nodes[" + std::to_string(n) + "]";
    if (n < 0 || n >= int(model.nodes.size()))
      throw InputError(path, "scene", "node " + std::to_string(n) + " does not exist");
    if (on_path.count(n) || depth > 256) throw InputError(path, where, "node hierarchy has a cycle");
    if (++visits > kMaxVisits)
      throw InputError(path, where, "the scene instances more than " + std::to_string(kMaxVisits) + " nodes");
    on_path.insert(n);
    const auto& node = model.nodes[n];
    const Mat4 world = mul(parent, local_transform(node, path, n));
    if (node.mesh >= 0) add_mesh(node.mesh, world, where);
    for (int c : node.children) visit(c, world, depth + 1);
    on_path.erase(n);
  }

  void add_mesh(int mesh, const Mat4& world, const std::string& where) {
    if (mesh >= int(model.meshes.size()))
      throw InputError(path, where + ".mesh", "mesh " + std::to_string(mesh) + " does not exist");
    ++rep.nodes;
    const auto& prims = model.meshes[mesh].primitives;
    for (int p = 0; p < int(prims.size()); ++p) {
      const int mode = prims[p].mode < 0 ? TINYGLTF_MODE_TRIANGLES : prims[p].mode;
      if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
          mode != TINYGLTF_MODE_TRIANGLE_FAN) {
        ++rep.skipped_primitives;
        continue;
      }
      parts.push_back(read_primitive(rd, model, mesh, p, world, path));
      ++rep.primitives;
      const Mesh& m = parts.back().mesh;
      bytes = io::sat_add(bytes, io::sat_mul(m.positions.size(), 3 * sizeof(Vec3f)) + m.triangles.size() * 12);
      io::check_memory_claim(path, where, "the scene's meshes", bytes, io::effective_limit(0));
    }
  }
};

}  // namespace

Mesh read_gltf(const std::string& path, GltfReadReport* report) {
  GltfReadReport rep;
  const tinygltf::Model model = load(path, rep.warnings);
  const Reader rd(model, path);
  std::vector<int> roots;
  if (!model.scenes.empty()) {
    const int s = model.defaultScene >= 0 && model.defaultScene < int(model.scenes.size()) ? model.defaultScene : 0;
    roots = model.scenes[s].nodes;
  } else {
    std::vector<char> child(model.nodes.size(), 0);
    for (const auto& n : model.nodes)
      for (int c : n.children)
        if (c >= 0 && c < int(child.size())) child[c] = 1;
    for (int n = 0; n < int(model.nodes.size()); ++n)
      if (!child[n]) roots.push_back(n);
  }
  SceneWalk walk{model, rd, path, rep, {}, {}, 0, 0};
  for (int r : roots) walk.visit(r, identity(), 0);
  std::vector<Part>& parts = walk.parts;
  if (rep.skipped_primitives > 0)
    rep.warnings.push_back(std::to_string(rep.skipped_primitives) + " point or line primitive(s) skipped");
  Mesh mesh;
  rep.had_normals = rep.had_uvs = !parts.empty();
  for (const Part& p : parts) rep.had_normals &= p.normals, rep.had_uvs &= p.uvs;
  bool some_uvs = false;
  for (const Part& p : parts) some_uvs |= p.uvs;
  if (some_uvs && !rep.had_uvs) rep.warnings.push_back("only some primitives have TEXCOORD_0: UVs ignored");
  for (const Part& p : parts) {
    const auto base = std::uint32_t(mesh.positions.size());
    mesh.positions.insert(mesh.positions.end(), p.mesh.positions.begin(), p.mesh.positions.end());
    if (rep.had_normals) mesh.normals.insert(mesh.normals.end(), p.mesh.normals.begin(), p.mesh.normals.end());
    if (rep.had_uvs) mesh.uvs.insert(mesh.uvs.end(), p.mesh.uvs.begin(), p.mesh.uvs.end());
    for (auto t : p.mesh.triangles) mesh.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  }
  if (mesh.triangles.empty())
    throw InputError(path, "",
                     rep.primitives == 0 ? "the scene has no triangle primitive" : "the scene has no triangles");
  rep.clean = clean_mesh(mesh, {}, path);
  rep.warnings.insert(rep.warnings.end(), rep.clean.warnings.begin(), rep.clean.warnings.end());
  if (report) *report = std::move(rep);
  return mesh;
}

namespace {
template <class T>
int add_view(tinygltf::Model& m, const std::vector<T>& data, int target) {
  auto& buf = m.buffers[0].data;
  while (buf.size() % 4) buf.push_back(0);
  tinygltf::BufferView v;
  v.buffer = 0;
  v.byteOffset = buf.size();
  v.byteLength = data.size() * sizeof(T);
  v.target = target;
  const auto* p = reinterpret_cast<const unsigned char*>(data.data());
  buf.insert(buf.end(), p, p + v.byteLength);
  m.bufferViews.push_back(v);
  return int(m.bufferViews.size()) - 1;
}

int add_accessor(tinygltf::Model& m, int view, int component, int type, std::size_t count) {
  tinygltf::Accessor a;
  a.bufferView = view;
  a.byteOffset = 0;
  a.componentType = component;
  a.type = type;
  a.count = count;
  m.accessors.push_back(a);
  return int(m.accessors.size()) - 1;
}
}  // namespace

void write_gltf(const std::string& path, const Mesh& mesh, const std::vector<Vec3f>& colors, bool binary) {
  if (!colors.empty() && colors.size() != mesh.positions.size())
    throw InputError(
        path, "COLOR_0",
        std::to_string(colors.size()) + " colours for " + std::to_string(mesh.positions.size()) + " vertices");
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "lucent";
  m.buffers.resize(1);
  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  const int pv = add_view(m, mesh.positions, TINYGLTF_TARGET_ARRAY_BUFFER);
  prim.attributes["POSITION"] =
      add_accessor(m, pv, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, mesh.positions.size());
  const auto b = mesh.bounds();  // POSITION needs min and max (glTF 2.0 §5.1.1)
  m.accessors.back().minValues = {b[0].x, b[0].y, b[0].z};
  m.accessors.back().maxValues = {b[1].x, b[1].y, b[1].z};
  if (!mesh.normals.empty()) {
    const int nv = add_view(m, mesh.normals, TINYGLTF_TARGET_ARRAY_BUFFER);
    prim.attributes["NORMAL"] =
        add_accessor(m, nv, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, mesh.normals.size());
  }
  if (mesh.has_uvs()) {
    const int uv = add_view(m, mesh.uvs, TINYGLTF_TARGET_ARRAY_BUFFER);
    prim.attributes["TEXCOORD_0"] =
        add_accessor(m, uv, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, mesh.uvs.size());
  }
  if (!colors.empty()) {
    std::vector<Vec3f> c(colors);
    for (auto& v : c) {
      auto clamp01 = [](float x) { return std::isfinite(x) ? std::clamp(x, 0.0f, 1.0f) : 0.0f; };
      v = {clamp01(v.x), clamp01(v.y), clamp01(v.z)};
    }
    const int cv = add_view(m, c, TINYGLTF_TARGET_ARRAY_BUFFER);
    prim.attributes["COLOR_0"] = add_accessor(m, cv, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, c.size());
  }
  std::vector<std::uint32_t> idx;
  idx.reserve(mesh.triangles.size() * 3);
  for (const auto& t : mesh.triangles) idx.insert(idx.end(), t.begin(), t.end());
  const int iv = add_view(m, idx, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  prim.indices = add_accessor(m, iv, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, idx.size());
  // Unlit material: viewers show COLOR_0 (the rendered radiance) as it is, not relit.
  tinygltf::Material mat;
  mat.name = "lucent-radiance";
  mat.pbrMetallicRoughness.metallicFactor = 0;
  mat.pbrMetallicRoughness.roughnessFactor = 1;
  mat.extensions["KHR_materials_unlit"] = tinygltf::Value(tinygltf::Value::Object());
  m.materials.push_back(mat);
  m.extensionsUsed.push_back("KHR_materials_unlit");
  prim.material = 0;
  tinygltf::Mesh gm;
  gm.primitives.push_back(prim);
  m.meshes.push_back(gm);
  tinygltf::Node node;
  node.mesh = 0;
  m.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes.push_back(0);
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToFile(&m, path, false, true, !binary, binary))
    throw InputError(path, "", "cannot write the glTF file");
}

}  // namespace lucent
