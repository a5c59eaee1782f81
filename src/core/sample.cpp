// Sample construction and small whole-sample queries.
#include "lucent/sample.hpp"

#include "lucent/error.hpp"

#include <cmath>
#include <string>

namespace lucent {

Sample::Sample(int width, int height, int radius, double pitch_mm)
    : W_(width), H_(height), win_{radius}, pitch_(pitch_mm) {
  if (width <= 0 || height <= 0 || radius < 0)
    throw InputError("", "", "sample size " + std::to_string(width) + "x" + std::to_string(height) +
                                 " with window radius " + std::to_string(radius) + " is impossible");
  if (!(pitch_mm > 0) || !std::isfinite(pitch_mm))
    throw InputError("", "", "sample pitch must be a positive number of mm, got " + std::to_string(pitch_mm));
  data_.assign(static_cast<std::size_t>(kChannels) * points() * win_.size(), 0.0f);
}

std::size_t Sample::valid_entries() const {
  std::size_t n = 0;
  for (int i = 0; i < points(); ++i)
    for (int k = 0; k < win_.size(); ++k) n += valid(i, k) ? 1 : 0;
  return n;
}

double Sample::window_albedo(int c, int i) const {
  double s = 0;
  for (int k = 0; k < win_.size(); ++k)
    if (valid(i, k)) s += at(c, i, k);
  return s * pitch_ * pitch_;
}

}  // namespace lucent
