// Stroke geometry (edit/stroke.hpp): point and segment distances to a polyline, sides, proper
// crossings, and the length of a segment inside the union of the capsules of its segments.
#include "edit/stroke.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "lucent/error.hpp"

namespace lucent::edit {

namespace {

struct V {
  double x, y;
};
V sub(PixelPoint a, PixelPoint b) {
  return {a.x - b.x, a.y - b.y};
}
double dot(V a, V b) {
  return a.x * b.x + a.y * b.y;
}
double cross(V a, V b) {
  return a.x * b.y - a.y * b.x;
}

// Nearest point of segment ab to p: parameter u in [0, 1] and the distance.
double seg_point(PixelPoint a, PixelPoint b, PixelPoint p, double& u) {
  const V d = sub(b, a), q = sub(p, a);
  const double l2 = dot(d, d);
  u = l2 > 0 ? std::clamp(dot(q, d) / l2, 0.0, 1.0) : 0.0;
  return std::hypot(q.x - u * d.x, q.y - u * d.y);
}

// Proper intersection of segments ab and cd (interior crossing, endpoints strictly apart).
bool proper(PixelPoint a, PixelPoint b, PixelPoint c, PixelPoint d) {
  const double d1 = cross(sub(b, a), sub(c, a)), d2 = cross(sub(b, a), sub(d, a));
  const double d3 = cross(sub(d, c), sub(a, c)), d4 = cross(sub(d, c), sub(b, c));
  return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

// Any intersection (touching included).
bool touches(PixelPoint a, PixelPoint b, PixelPoint c, PixelPoint d) {
  if (proper(a, b, c, d)) return true;
  double u;
  return seg_point(c, d, a, u) == 0 || seg_point(c, d, b, u) == 0 || seg_point(a, b, c, u) == 0 ||
         seg_point(a, b, d, u) == 0;
}

// Parameter interval [t0, t1] of p(t) = a + t (b - a), t in R, inside the disk (c, r); false if none.
bool disk_interval(PixelPoint a, V dir, PixelPoint c, double r, double& t0, double& t1) {
  const V q = sub(a, c);
  const double A = dot(dir, dir), B = 2 * dot(q, dir), C = dot(q, q) - r * r;
  if (A == 0) return false;
  const double disc = B * B - 4 * A * C;
  if (disc < 0) return false;
  const double s = std::sqrt(disc);
  t0 = (-B - s) / (2 * A);
  t1 = (-B + s) / (2 * A);
  return true;
}

// The same for the rectangle of capsule c0 c1 (|cross| <= r along the axis, projection in [0, L]).
bool slab_interval(PixelPoint a, V dir, PixelPoint c0, PixelPoint c1, double r, double& t0, double& t1) {
  const V axis = sub(c1, c0);
  const double L = std::hypot(axis.x, axis.y);
  if (L == 0) return false;
  const V n{-axis.y / L, axis.x / L}, e{axis.x / L, axis.y / L};
  const V q = sub(a, c0);
  double lo = -1e300, hi = 1e300;
  auto clip = [&](double p0, double dp, double mn, double mx) {
    if (dp == 0) return p0 >= mn && p0 <= mx;
    double u0 = (mn - p0) / dp, u1 = (mx - p0) / dp;
    if (u0 > u1) std::swap(u0, u1);
    lo = std::max(lo, u0);
    hi = std::min(hi, u1);
    return lo <= hi;
  };
  if (!clip(dot(q, n), dot(dir, n), -r, r) || !clip(dot(q, e), dot(dir, e), 0, L)) return false;
  t0 = lo;
  t1 = hi;
  return true;
}

}  // namespace

Stroke::Stroke(const std::vector<PixelPoint>& points, double width) : p_(points), width_(width) {
  if (p_.size() < 2) throw InputError("", "block.points", "a stroke needs at least 2 points");
  double length = 0;
  for (std::size_t n = 0; n < p_.size(); ++n) {
    if (!std::isfinite(p_[n].x) || !std::isfinite(p_[n].y))
      throw InputError("", "block.points[" + std::to_string(n) + "]", "coordinates must be finite");
    if (n) length += std::hypot(p_[n].x - p_[n - 1].x, p_[n].y - p_[n - 1].y);
  }
  if (!(length > 0)) throw InputError("", "block.points", "the stroke has zero length");
  if (!(width > 0) || !std::isfinite(width)) throw InputError("", "block.width", "the width must be > 0 pixels");
}

double Stroke::distance(PixelPoint p) const {
  double best = 1e300, u;
  for (std::size_t n = 0; n + 1 < p_.size(); ++n) best = std::min(best, seg_point(p_[n], p_[n + 1], p, u));
  return best;
}

int Stroke::side(PixelPoint p) const {
  double best = 1e300, bu = 0;
  std::size_t bn = 0;
  for (std::size_t n = 0; n + 1 < p_.size(); ++n) {
    double u;
    const double d = seg_point(p_[n], p_[n + 1], p, u);
    if (d < best - 1e-12) best = d, bn = n, bu = u;
  }
  if (best < 1e-9) return 0;
  const std::size_t last = p_.size() - 2;
  if ((bn == 0 && bu == 0.0) || (bn == last && bu == 1.0)) return 0;  // beyond an end
  double c = cross(sub(p_[bn + 1], p_[bn]), sub(p, p_[bn]));
  // At an interior vertex both neighbouring segments are nearest: their sides agree on the
  // outside of the bend; add them.
  if (bu == 1.0 && bn < last) c += cross(sub(p_[bn + 2], p_[bn + 1]), sub(p, p_[bn + 1]));
  if (bu == 0.0 && bn > 0) c += cross(sub(p_[bn], p_[bn - 1]), sub(p, p_[bn - 1]));
  return c > 0 ? 1 : (c < 0 ? -1 : 0);
}

bool Stroke::crosses(PixelPoint a, PixelPoint b) const {
  for (std::size_t n = 0; n + 1 < p_.size(); ++n)
    if (proper(a, b, p_[n], p_[n + 1])) return true;
  return false;
}

double Stroke::segment_distance(PixelPoint a, PixelPoint b) const {
  double best = 1e300, u;
  for (std::size_t n = 0; n + 1 < p_.size(); ++n) {
    const PixelPoint c = p_[n], d = p_[n + 1];
    if (touches(a, b, c, d)) return 0;
    best = std::min({best, seg_point(c, d, a, u), seg_point(c, d, b, u), seg_point(a, b, c, u), seg_point(a, b, d, u)});
  }
  return best;
}

double Stroke::length_inside(PixelPoint a, PixelPoint b) const {
  const V dir = sub(b, a);
  const double len = std::hypot(dir.x, dir.y), r = 0.5 * width_;
  if (len == 0) return 0;
  // Each capsule is convex, so the line meets it in one interval (union of its two disks and its
  // rectangle); the band is the union of the capsules' intervals, clipped to [0, 1].
  std::vector<std::pair<double, double>> iv;
  for (std::size_t n = 0; n + 1 < p_.size(); ++n) {
    double lo = 1e300, hi = -1e300, t0, t1;
    if (disk_interval(a, dir, p_[n], r, t0, t1)) lo = std::min(lo, t0), hi = std::max(hi, t1);
    if (disk_interval(a, dir, p_[n + 1], r, t0, t1)) lo = std::min(lo, t0), hi = std::max(hi, t1);
    if (slab_interval(a, dir, p_[n], p_[n + 1], r, t0, t1)) lo = std::min(lo, t0), hi = std::max(hi, t1);
    lo = std::max(lo, 0.0);
    hi = std::min(hi, 1.0);
    if (lo < hi) iv.emplace_back(lo, hi);
  }
  std::sort(iv.begin(), iv.end());
  double total = 0, cur_lo = 0, cur_hi = -1;
  for (const auto& [lo, hi] : iv) {
    if (lo > cur_hi) {
      if (cur_hi > cur_lo) total += cur_hi - cur_lo;
      cur_lo = lo;
      cur_hi = hi;
    } else {
      cur_hi = std::max(cur_hi, hi);
    }
  }
  if (cur_hi > cur_lo) total += cur_hi - cur_lo;
  return total * len;
}

double Stroke::open_share(PixelPoint a, PixelPoint b) const {
  return 1.0 - std::min(1.0, length_inside(a, b) / width_);
}

}  // namespace lucent::edit
