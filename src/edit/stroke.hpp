// Geometry of a light-blocking stroke: a polyline with a width in sample pixel coordinates.
// The transmission of a window pair (x_i, x_o) is 1 - strength min(1, L / width), L the length
// of the segment x_i x_o inside the band of the stroke (a thin absorbing wall): a pair that
// crosses the band is scaled by 1 - strength, one that only grazes it less.
#pragma once
#include <vector>

#include "lucent/edit.hpp"

namespace lucent::edit {

class Stroke {
 public:
  /// Throws InputError for fewer than 2 vertices, zero-length polylines, width <= 0 or
  /// non-finite coordinates.
  Stroke(const std::vector<PixelPoint>& points, double width);

  double width() const { return width_; }
  /// Distance from p to the centre line.
  double distance(PixelPoint p) const;
  /// Which side of the centre line p lies on: +1 / -1, or 0 on the line and beyond its two ends
  /// (where the nearest point of the line is an end point).
  int side(PixelPoint p) const;
  /// True when segment ab properly crosses the centre line (a and b strictly on opposite sides of
  /// one of its segments, the crossing inside both).
  bool crosses(PixelPoint a, PixelPoint b) const;
  /// Smallest distance between segment ab and the centre line.
  double segment_distance(PixelPoint a, PixelPoint b) const;
  /// Length of segment ab inside the band {p : distance(p) <= width / 2}.
  double length_inside(PixelPoint a, PixelPoint b) const;
  /// 1 - min(1, length_inside / width): the unblocked share of the pair at strength 1.
  double open_share(PixelPoint a, PixelPoint b) const;

 private:
  std::vector<PixelPoint> p_;
  double width_;
};

}  // namespace lucent::edit
