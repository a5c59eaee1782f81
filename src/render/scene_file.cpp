// The JSON scene file of `lucent render` (docs/rendering.md, "Scene file"): mesh, materials,
// mapping, lights, camera, image and integrator. Strict: unknown keys are errors (they are
// usually typos), and every error names the file and the JSON path.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include "lucent/error.hpp"
#include "lucent/render.hpp"

namespace lucent {

namespace {

using json = nlohmann::json;

// A scene file is a few hundred bytes; anything near this is not one.
constexpr std::uint64_t kMaxSceneBytes = 16 << 20;

class Obj {
 public:
  Obj(const json& j, std::string path, const std::string& file) : j_(j), path_(std::move(path)), file_(file) {
    if (!j.is_object()) fail(path_, "must be an object");
  }
  /// Every key the file holds must have been asked for.
  void done() const {
    for (auto it = j_.begin(); it != j_.end(); ++it)
      if (!known_.count(it.key())) fail(at(it.key()), "unknown key (see docs/rendering.md, Scene file)");
  }
  [[noreturn]] void fail(const std::string& where, const std::string& msg) const {
    throw InputError(file_, where, msg);
  }
  std::string at(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  const json* get(const std::string& key) {
    known_.insert(key);
    const auto it = j_.find(key);
    return it == j_.end() ? nullptr : &*it;
  }
  double number(const std::string& key, double def, double lo, double hi) {
    const json* v = get(key);
    if (!v) return def;
    if (!v->is_number()) fail(at(key), "must be a number");
    const double x = v->get<double>();
    if (!std::isfinite(x) || x < lo || x > hi)
      fail(at(key), "must lie in [" + num(lo) + ", " + num(hi) + "], got " + num(x));
    return x;
  }
  int integer(const std::string& key, int def, int lo, int hi) {
    const json* v = get(key);
    if (!v) return def;
    if (!v->is_number_integer()) fail(at(key), "must be an integer");
    const auto x = v->get<long long>();
    if (x < lo || x > hi) fail(at(key), "must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return int(x);
  }
  bool boolean(const std::string& key, bool def) {
    const json* v = get(key);
    if (!v) return def;
    if (!v->is_boolean()) fail(at(key), "must be true or false");
    return v->get<bool>();
  }
  std::string text(const std::string& key, const std::string& def) {
    const json* v = get(key);
    if (!v) return def;
    if (!v->is_string()) fail(at(key), "must be a string");
    return v->get<std::string>();
  }
  std::vector<double> numbers(const std::string& key, std::size_t n, std::vector<double> def) {
    const json* v = get(key);
    if (!v) return def;
    if (!v->is_array() || v->size() != n) fail(at(key), "must be an array of " + std::to_string(n) + " numbers");
    std::vector<double> out;
    for (std::size_t i = 0; i < n; ++i) {
      if (!(*v)[i].is_number()) fail(at(key) + "[" + std::to_string(i) + "]", "must be a number");
      out.push_back((*v)[i].get<double>());
      if (!std::isfinite(out.back())) fail(at(key) + "[" + std::to_string(i) + "]", "must be finite");
    }
    return out;
  }
  Vec3d vec(const std::string& key, Vec3d def) {
    const auto v = numbers(key, 3, {def.x, def.y, def.z});
    return {v[0], v[1], v[2]};
  }
  template <class F>
  auto parse_enum(const std::string& key, F&& parse, decltype(parse(std::string())) def) {
    const json* v = get(key);
    if (!v) return def;
    if (!v->is_string()) fail(at(key), "must be a string");
    try {
      return parse(v->get<std::string>());
    } catch (const InputError& e) {
      fail(at(key), e.what());
    }
  }

 private:
  static std::string num(double x) {
    std::ostringstream s;
    s << x;
    return s.str();
  }
  const json& j_;
  std::string path_;
  const std::string& file_;
  std::set<std::string> known_;
};

std::string resolve(const std::string& base, const std::string& p) {
  if (p.empty() || p.rfind("procedural:", 0) == 0 || std::filesystem::path(p).is_absolute()) return p;
  return (std::filesystem::path(base) / p).lexically_normal().string();
}

Light parse_light(Obj& o) {
  Light L;
  L.type = o.parse_enum("type", light_type_from_string, LightType::Directional);
  const auto c = o.numbers("color", 3, {1, 1, 1});
  for (int k = 0; k < 3; ++k) {
    if (c[k] < 0) o.fail(o.at("color"), "must not be negative");
    L.color[k] = c[k];
  }
  L.intensity = o.number("intensity", L.type == LightType::Ambient ? 0.06 : 1.0, 0, 1e9);
  const std::string frame = o.text("frame", L.type == LightType::Ambient ? "camera" : "mesh");
  if (frame != "mesh" && frame != "camera") o.fail(o.at("frame"), "must be \"mesh\" or \"camera\"");
  L.camera_relative = frame == "camera";
  L.direction = o.vec("direction", L.type == LightType::Ambient ? Vec3d{0, 1, 0} : Vec3d{-0.55, 0.65, 0.55});
  L.position = o.vec("position", L.position);
  if (o.get("target")) {
    L.target = o.vec("target", L.target);
    L.auto_target = false;
  }
  L.cone_deg = o.number("cone_deg", L.cone_deg, 1e-3, 89);
  L.falloff_deg = o.number("falloff_deg", L.falloff_deg, 0, 89);
  L.period_mm = o.number("period_mm", L.period_mm, 1e-6, 1e6);
  L.duty = o.number("duty", L.duty, 1e-3, 0.999);
  L.orientation_deg = o.number("orientation_deg", L.orientation_deg, -360, 360);
  L.elevation_deg = o.number("elevation_deg", L.elevation_deg, -89, 89);
  L.shadows = o.boolean("shadows", L.type != LightType::Ambient);
  o.done();
  return L;
}

void parse_mapping(Obj& o, MappingOptions& mp) {
  mp.mode = o.parse_enum("mode", mapping_mode_from_string, mp.mode);
  mp.wrap = o.parse_enum("wrap", wrap_mode_from_string, mp.wrap);
  mp.mm_per_uv = o.number("mm_per_uv", 0, 0, 1e9);
  mp.axis = o.vec("axis", mp.axis);
  const auto off = o.numbers("offset_mm", 2, {0, 0});
  mp.offset_x_mm = off[0], mp.offset_y_mm = off[1];
  mp.mm_per_unit = o.number("mm_per_unit", 0, 0, 1e9);
  mp.fit_size_mm = o.number("size_mm", 0, 0, 1e9);
  mp.max_edge_mm = o.number("max_edge_mm", 0, 0, 1e9);
  mp.max_vertices = std::size_t(o.integer("max_vertices", int(mp.max_vertices), 3, 50000000));
  o.done();
}

void parse_camera(Obj& o, CameraOptions& cam) {
  if (o.get("eye") || o.get("target")) {
    cam.auto_frame = false;
    cam.eye = o.vec("eye", cam.eye);
    cam.target = o.vec("target", cam.target);
  }
  cam.up = o.vec("up", cam.up);
  cam.fov_deg = o.number("fov_deg", cam.fov_deg, 1, 170);
  cam.azimuth_deg = o.number("azimuth_deg", cam.azimuth_deg, -3600, 3600);
  cam.elevation_deg = o.number("elevation_deg", cam.elevation_deg, -89.9, 89.9);
  cam.margin = o.number("margin", cam.margin, 0.1, 100);
  o.done();
}

void parse_image(Obj& o, RenderScene& s) {
  s.width = o.integer("width", s.width, 8, 16384);
  s.height = o.integer("height", s.height, 8, 16384);
  s.ssaa = o.integer("ssaa", s.ssaa, 1, 8);
  s.exposure = o.number("exposure", 0, 0, 1e12);
  const auto bg = o.numbers("background", 3, {s.background[0], s.background[1], s.background[2]});
  for (int k = 0; k < 3; ++k) {
    if (bg[k] < 0) o.fail(o.at("background"), "must not be negative");
    s.background[k] = bg[k];
  }
  o.done();
}

void parse_integrator(Obj& o, IntegratorOptions& in) {
  const std::string m = o.text("method", "hierarchical");
  if (m != "hierarchical" && m != "brute-force") o.fail(o.at("method"), "must be \"hierarchical\" or \"brute-force\"");
  in.method = m == "hierarchical" ? Integrator::Hierarchical : Integrator::BruteForce;
  in.epsilon = o.number("epsilon", in.epsilon, 0, 1e6);
  in.leaf_size = o.integer("leaf_size", in.leaf_size, 1, 64);
  in.irradiance_weighted = o.boolean("irradiance_weighted", in.irradiance_weighted);
  in.exit_fresnel = o.boolean("exit_fresnel", in.exit_fresnel);
  in.material_average = o.boolean("material_average", in.material_average);
  in.node_quadrature = o.boolean("node_quadrature", in.node_quadrature);
  in.window_edges = o.boolean("window_edges", in.window_edges);
  in.power_cut = o.boolean("power_cut", in.power_cut);
  o.done();
}

// A regular file of bounded size, read without blocking on a FIFO (src/io's readers do the same;
// render/ does not depend on io/, DESIGN §3).
std::string read_scene_text(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw InputError(path, "", std::string("cannot open the scene file: ") + std::strerror(errno));
  struct stat st {};
  std::string text;
  const bool regular = ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode);
  if (regular && std::uint64_t(st.st_size) <= kMaxSceneBytes) {
    text.resize(std::size_t(st.st_size));
    std::size_t got = 0;
    while (got < text.size()) {
      const ssize_t n = ::read(fd, &text[got], text.size() - got);
      if (n <= 0) break;
      got += std::size_t(n);
    }
    text.resize(got);
  }
  ::close(fd);
  if (!regular) throw InputError(path, "", "is not a regular file (lucent reads regular files only)");
  if (std::uint64_t(st.st_size) > kMaxSceneBytes)
    throw InputError(path, "", "is " + std::to_string(st.st_size) + " bytes, too large for a scene file");
  return text;
}

}  // namespace

RenderScene read_render_scene(const std::string& path) {
  // A regular file of bounded size (a FIFO or a folder is refused before parsing).
  const std::string text = read_scene_text(path);
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(path, "byte " + std::to_string(e.byte), std::string("not valid JSON: ") + e.what());
  } catch (const json::exception& e) {  // out_of_range: a number too large for a double
    throw InputError(path, "", std::string("not valid JSON: ") + e.what());
  }
  const std::string base = std::filesystem::path(path).parent_path().string();
  RenderScene s;
  Obj root(j, "", path);
  s.mesh = resolve(base, root.text("mesh", ""));
  if (const json* m = root.get("materials")) {
    Obj o(*m, "materials", path);
    s.sample = resolve(base, o.text("measured", ""));
    s.subedit = resolve(base, o.text("subedit", ""));
    s.model = resolve(base, o.text("ours", ""));
    o.done();
  }
  if (const json* m = root.get("mapping")) {
    Obj o(*m, "mapping", path);
    parse_mapping(o, s.mapping);
  }
  if (const json* l = root.get("lights")) {
    if (!l->is_array()) throw InputError(path, "lights", "must be an array of light objects");
    for (std::size_t i = 0; i < l->size(); ++i) {
      Obj o((*l)[i], "lights[" + std::to_string(i) + "]", path);
      s.lights.push_back(parse_light(o));
    }
  }
  if (const json* c = root.get("camera")) {
    Obj o(*c, "camera", path);
    parse_camera(o, s.camera);
  }
  if (const json* im = root.get("image")) {
    Obj o(*im, "image", path);
    parse_image(o, s);
  }
  if (const json* in = root.get("integrator")) {
    Obj o(*in, "integrator", path);
    parse_integrator(o, s.integrator);
  }
  s.ior = root.number("ior", s.ior, 1, 3);
  root.done();
  return s;
}

}  // namespace lucent
