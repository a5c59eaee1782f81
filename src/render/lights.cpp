// Light types, the default lighting, resolving lights into the renderer's frame, their kernel
// packing, and the Fresnel transmittances (eq. 1's F_i and F_o).
#include "render/lights.hpp"

#include <cmath>
#include <string>

#include "lucent/error.hpp"
#include "render/surface.hpp"

namespace lucent {

const char* to_string(LightType t) {
  switch (t) {
    case LightType::Directional:
      return "directional";
    case LightType::Point:
      return "point";
    case LightType::Spot:
      return "spot";
    case LightType::Stripe:
      return "stripe";
    case LightType::Back:
      return "back";
    case LightType::Ambient:
      return "ambient";
  }
  return "?";
}

LightType light_type_from_string(const std::string& s) {
  for (LightType t : {LightType::Directional, LightType::Point, LightType::Spot, LightType::Stripe, LightType::Back,
                      LightType::Ambient})
    if (s == to_string(t)) return t;
  throw InputError("", "type", "unknown light type '" + s + "' (directional, point, spot, stripe, back, ambient)");
}

std::vector<Light> default_lights() {
  Light key;  // from the upper left of the camera, slightly in front
  key.type = LightType::Directional;
  key.camera_relative = true;
  key.direction = {-0.55, 0.65, 0.55};
  key.intensity = 1.0;
  return {key, ambient_sky(0.06)};
}

Light ambient_sky(double intensity) {
  Light sky;
  sky.type = LightType::Ambient;
  sky.camera_relative = true;
  sky.direction = {0, 1, 0};
  sky.intensity = intensity;
  sky.shadows = false;
  return sky;
}

}  // namespace lucent

namespace lucent::render {

double fresnel_transmittance(double ci, double eta) {
  ci = std::min(1.0, std::max(0.0, ci));
  const double st2 = (1 - ci * ci) / (eta * eta);
  const double ct = std::sqrt(std::max(0.0, 1 - st2));
  const double rs = (ci - eta * ct) / (ci + eta * ct), rp = (eta * ci - ct) / (eta * ci + ct);
  return 1 - 0.5 * (rs * rs + rp * rp);
}

double diffuse_transmittance(double eta) {
  const int n = 2000;  // midpoint rule over theta; smooth integrand
  const double h = 1.5707963267948966 / n;
  double s = 0;
  for (int k = 0; k < n; ++k) {
    const double th = (k + 0.5) * h;
    s += fresnel_transmittance(std::cos(th), eta) * std::cos(th) * std::sin(th);
  }
  return 2 * s * h;
}

namespace {

Vec3 v3(Vec3d v) {
  return {v.x, v.y, v.z};
}
bool finite(Vec3d v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

struct CamBasis {
  Vec3 right, up, back;  // back: towards the viewer
};

CamBasis camera_basis(const CameraFrame& c, const Surface& s) {
  const Vec3 f = normalize(s.to_mm(v3(c.target)) - s.to_mm(v3(c.eye)));
  Vec3 r = normalize(cross(f, v3(c.up)));
  if (length(r) == 0) r = normalize(cross(f, Vec3{0, 0, 1}));
  const Vec3 u = cross(r, f);
  return {r, u, -f};
}

}  // namespace

std::vector<ResolvedLight> resolve_lights(const std::vector<Light>& lights, const Surface& s, const CameraFrame& cam) {
  std::vector<ResolvedLight> out;
  const CamBasis cb = camera_basis(cam, s);
  // Object's bounding radius in mm (camera-relative positions are in these units).
  const auto b = s.mesh.bounds();
  const double radius = 0.5 * length(Vec3(b[1]) - Vec3(b[0]));
  for (std::size_t i = 0; i < lights.size(); ++i) {
    const Light& L = lights[i];
    const std::string where = "lights[" + std::to_string(i) + "]";
    if (!finite(L.direction) || !finite(L.position) || !finite(L.target) || !std::isfinite(L.intensity) ||
        L.intensity < 0)
      throw InputError("", where, "has a NaN, infinite or negative value");
    for (double c : L.color)
      if (!std::isfinite(c) || c < 0) throw InputError("", where + ".color", "must be finite and >= 0");
    auto dir = [&](Vec3d d) {  // a direction in the renderer frame
      const Vec3 v = v3(d);
      return L.camera_relative ? cb.right * v.x + cb.up * v.y + cb.back * v.z : v;
    };
    auto point = [&](Vec3d p) { return L.camera_relative ? dir(p) * radius : s.to_mm(v3(p)); };
    ResolvedLight r;
    for (int c = 0; c < 3; ++c) r.rgb[c] = L.color[c] * L.intensity;
    r.shadows = L.shadows;
    switch (L.type) {
      case LightType::Directional:
      case LightType::Ambient:
        r.type = L.type == LightType::Ambient ? KernelLight::Ambient : KernelLight::Directional;
        r.direction = normalize(dir(L.direction));
        if (length(r.direction) == 0) throw InputError("", where + ".direction", "is zero");
        break;
      case LightType::Back: {
        const double el = L.elevation_deg * 3.141592653589793 / 180;
        r.type = KernelLight::Directional;  // the light sits behind the object, facing the camera
        r.direction = normalize(-cb.back * std::cos(el) + cb.up * std::sin(el));
        break;
      }
      case LightType::Point:
      case LightType::Spot:
      case LightType::Stripe: {
        r.type = L.type == LightType::Point  ? KernelLight::Point
                 : L.type == LightType::Spot ? KernelLight::Spot
                                             : KernelLight::Stripe;
        r.position = point(L.position);
        const Vec3 target = L.auto_target ? Vec3{0, 0, 0} : point(L.target);
        r.target_dist2 = dot(target - r.position, target - r.position);
        if (!(r.target_dist2 > 0)) throw InputError("", where, "the light sits at its target");
        r.direction = normalize(target - r.position);
        if (!(L.cone_deg > 0 && L.cone_deg < 90) || !(L.falloff_deg >= 0 && L.cone_deg + L.falloff_deg < 90))
          throw InputError("", where + ".cone_deg", "cone + falloff must lie in (0, 90) degrees");
        const double deg = 3.141592653589793 / 180;
        r.cos_inner = std::cos(L.cone_deg * deg);
        r.cos_outer = std::cos((L.cone_deg + std::max(L.falloff_deg, 1e-3)) * deg);
        if (L.type == LightType::Stripe) {
          if (!(L.period_mm > 0)) throw InputError("", where + ".period_mm", "must be > 0");
          if (!(L.duty > 0 && L.duty < 1)) throw InputError("", where + ".duty", "must lie in (0, 1)");
          Vec3 r0 = normalize(cross(r.direction, cb.up));
          if (length(r0) == 0) r0 = normalize(cross(r.direction, cb.right));
          const Vec3 u0 = cross(r0, r.direction);
          const double o = L.orientation_deg * deg;
          r.across = r0 * std::cos(o) + u0 * std::sin(o);
          r.period_tan = L.period_mm / std::sqrt(r.target_dist2);
          r.duty = L.duty;
        }
        break;
      }
    }
    out.push_back(r);
  }
  return out;
}

std::vector<float> pack_lights(const std::vector<ResolvedLight>& lights) {
  std::vector<float> p;
  for (const ResolvedLight& l : lights) {
    const float v[20] = {float(l.rgb[0]),      float(l.rgb[1]),      float(l.rgb[2]),       float(int(l.type)),
                         float(l.position.x),  float(l.position.y),  float(l.position.z),   l.shadows ? 1.0f : 0.0f,
                         float(l.direction.x), float(l.direction.y), float(l.direction.z),  float(l.cos_outer),
                         float(l.across.x),    float(l.across.y),    float(l.across.z),     float(l.period_tan),
                         float(l.duty),        float(l.cos_inner),   float(l.target_dist2), 0.0f};
    p.insert(p.end(), v, v + 20);
  }
  if (p.empty()) p.assign(20, 0.0f);  // a valid buffer for zero lights
  return p;
}

}  // namespace lucent::render
