// Picture layout on top of the drawing primitives: colour bars with ticks, captions, side-by-side
// stacks, contact sheets and line plots (benchmark and error curves), all display-encoded RGB.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "lucent/image.hpp"

namespace lucent {

namespace {

const Color kInk{0.1f, 0.1f, 0.1f};
const Color kGridInk{0.85f, 0.85f, 0.85f};

/// Short label of a tick value: 3 significant digits, exponent form when very large or small.
std::string tick_text(double v) {
  char buf[32];
  const double a = std::fabs(v);
  if (v == 0)
    return "0";
  else if (a >= 1e4 || a < 1e-2)
    std::snprintf(buf, sizeof buf, "%.1e", v);
  else
    std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

/// "Nice" tick positions covering [lo, hi] (linear) or the decades within it (log).
std::vector<double> ticks(double lo, double hi, bool log, int target = 5) {
  std::vector<double> t;
  if (!(hi > lo)) return {lo};
  if (log && lo > 0) {
    for (double e = std::ceil(std::log10(lo) - 1e-9); e <= std::log10(hi) + 1e-9; e += 1) t.push_back(std::pow(10, e));
    if (t.size() >= 2) return t;
    return {lo, hi};
  }
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step)
    t.push_back(std::fabs(v) < step * 1e-9 ? 0.0 : v);
  return t;
}

}  // namespace

Image colorbar(int height, ColorMap map, double lo, double hi, bool log, const std::string& label, Color bg) {
  const bool use_log = log && lo > 0 && hi > lo;
  const std::vector<double> tk = ticks(lo, hi, use_log);
  int label_w = 0;
  for (double v : tk) label_w = std::max(label_w, text_width(tick_text(v)));
  const int bar_w = 16, top = label.empty() ? 4 : 14, bottom = 4;
  height = std::max(height, 40);
  Image out(std::max(bar_w + 6 + label_w + 4, text_width(label) + 4), height, 3);
  fill_rect(out, 0, 0, out.width, out.height, bg);
  if (!label.empty()) draw_text(out, 2, 2, label, kInk);
  const int h = height - top - bottom;
  const double a = use_log ? std::log10(lo) : lo, b = use_log ? std::log10(hi) : hi;
  for (int y = 0; y < h; ++y) {
    const double t = 1.0 - (y + 0.5) / h;
    fill_rect(out, 2, top + y, bar_w, 1, color_at(map, t));
  }
  draw_rect(out, 1, top - 1, bar_w + 2, h + 2, kInk);
  for (double v : tk) {
    const double pos = use_log ? std::log10(v) : v;
    const double t = b > a ? (pos - a) / (b - a) : 0.5;
    const int y = top + static_cast<int>(std::lround((1.0 - t) * (h - 1)));
    fill_rect(out, bar_w + 2, y, 4, 1, kInk);
    draw_text(out, bar_w + 8, std::clamp(y - 3, 0, height - 8), tick_text(v), kInk);
  }
  return out;
}

Image captioned(const Image& image, const std::string& caption, Color bg, int scale) {
  const int th = text_height(caption, scale) + 4;
  Image out(std::max(image.width, text_width(caption, scale) + 4), image.height + th, 3);
  fill_rect(out, 0, 0, out.width, out.height, bg);
  draw_text(out, (out.width - text_width(caption, scale)) / 2, 2, caption, kInk, scale);
  paste(out, image, (out.width - image.width) / 2, th);
  return out;
}

Image hstack(const std::vector<Image>& images, int gap, Color bg) {
  int w = 0, h = 0;
  for (const auto& im : images) w += im.width, h = std::max(h, im.height);
  w += gap * std::max<int>(0, static_cast<int>(images.size()) - 1);
  Image out(std::max(w, 1), std::max(h, 1), 3);
  fill_rect(out, 0, 0, out.width, out.height, bg);
  int x = 0;
  for (const auto& im : images) paste(out, im, x, 0), x += im.width + gap;
  return out;
}

Image vstack(const std::vector<Image>& images, int gap, Color bg) {
  int w = 0, h = 0;
  for (const auto& im : images) h += im.height, w = std::max(w, im.width);
  h += gap * std::max<int>(0, static_cast<int>(images.size()) - 1);
  Image out(std::max(w, 1), std::max(h, 1), 3);
  fill_rect(out, 0, 0, out.width, out.height, bg);
  int y = 0;
  for (const auto& im : images) paste(out, im, 0, y), y += im.height + gap;
  return out;
}

Image grid(const std::vector<Image>& images, int columns, int gap, Color bg) {
  columns = std::max(1, columns);
  int cw = 1, ch = 1;
  for (const auto& im : images) cw = std::max(cw, im.width), ch = std::max(ch, im.height);
  const int n = static_cast<int>(images.size());
  const int rows = std::max(1, (n + columns - 1) / columns), cols = std::min(columns, std::max(n, 1));
  Image out(cols * cw + (cols - 1) * gap, rows * ch + (rows - 1) * gap, 3);
  fill_rect(out, 0, 0, out.width, out.height, bg);
  for (int k = 0; k < n; ++k) paste(out, images[k], (k % columns) * (cw + gap), (k / columns) * (ch + gap));
  return out;
}

Image plot(const std::vector<PlotSeries>& series, const PlotOptions& o) {
  Image out(std::max(o.width, 200), std::max(o.height, 150), 3);
  fill_rect(out, 0, 0, out.width, out.height, {1, 1, 1});
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const auto& s : series)
    for (std::size_t k = 0; k < std::min(s.x.size(), s.y.size()); ++k) {
      const double x = s.x[k], y = s.y[k];
      if (!std::isfinite(x) || !std::isfinite(y) || (o.log_x && x <= 0) || (o.log_y && y <= 0)) continue;
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
  if (!(x1 >= x0)) x0 = 0, x1 = 1;
  if (!(y1 >= y0)) y0 = 0, y1 = 1;
  auto widen = [](double& a, double& b, bool log) {
    if (log) {
      a = std::pow(10, std::floor(std::log10(a) + 1e-9));
      b = std::pow(10, std::ceil(std::log10(b) - 1e-9));
      if (b <= a) b = a * 10;
    } else {
      if (b <= a) a -= 0.5, b += 0.5;
      const double pad = 0.05 * (b - a);
      a -= (a >= 0 && a - pad < 0) ? a : pad;
      b += pad;
    }
  };
  widen(x0, x1, o.log_x);
  widen(y0, y1, o.log_y);
  const int left = 64, right = 16, top = o.title.empty() ? 12 : 26, bottom = 40;
  const int pw = out.width - left - right, ph = out.height - top - bottom;
  auto map = [](double v, double a, double b, bool log) {
    return log ? (std::log10(v) - std::log10(a)) / (std::log10(b) - std::log10(a)) : (v - a) / (b - a);
  };
  auto px = [&](double x) { return left + static_cast<int>(std::lround(map(x, x0, x1, o.log_x) * pw)); };
  auto py = [&](double y) { return top + ph - static_cast<int>(std::lround(map(y, y0, y1, o.log_y) * ph)); };
  for (double t : ticks(x0, x1, o.log_x)) {
    const int x = px(t);
    fill_rect(out, x, top, 1, ph, kGridInk);
    const std::string s = tick_text(t);
    draw_text(out, x - text_width(s) / 2, top + ph + 6, s, kInk);
  }
  for (double t : ticks(y0, y1, o.log_y)) {
    const int y = py(t);
    fill_rect(out, left, y, pw, 1, kGridInk);
    const std::string s = tick_text(t);
    draw_text(out, left - 6 - text_width(s), y - 3, s, kInk);
  }
  draw_rect(out, left, top, pw + 1, ph + 1, kInk);
  if (!o.title.empty()) draw_text(out, (out.width - text_width(o.title)) / 2, 8, o.title, kInk);
  if (!o.x_label.empty()) draw_text(out, left + (pw - text_width(o.x_label)) / 2, out.height - 14, o.x_label, kInk);
  if (!o.y_label.empty()) draw_text(out, 4, top - 10 < 0 ? 0 : top - 10, o.y_label, kInk);
  int legend_y = top + 6;
  for (const auto& s : series) {
    int lx = -1, ly = -1;
    for (std::size_t k = 0; k < std::min(s.x.size(), s.y.size()); ++k) {
      const double x = s.x[k], y = s.y[k];
      if (!std::isfinite(x) || !std::isfinite(y) || (o.log_x && x <= 0) || (o.log_y && y <= 0)) continue;
      const int X = px(x), Y = py(y);
      if (lx >= 0) draw_line(out, lx, ly, X, Y, s.color, 2);
      if (s.markers) fill_rect(out, X - 2, Y - 2, 5, 5, s.color);
      lx = X, ly = Y;
    }
    if (!s.name.empty()) {
      const int lxp = left + pw - 12 - text_width(s.name) - 18;
      fill_rect(out, lxp, legend_y + 2, 14, 3, s.color);
      draw_text(out, lxp + 18, legend_y, s.name, kInk);
      legend_y += 11;
    }
  }
  return out;
}

}  // namespace lucent
