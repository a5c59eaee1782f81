// The Image value type, colour maps and the drawing primitives of image.hpp (no I/O here:
// PNG and EXR files are in src/io/image_file.cpp).
#include "lucent/image.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/font.hpp"
#include "lucent/error.hpp"

namespace lucent {

Image::Image(int w, int h, int c, float fill) : width(w), height(h), channels(c) {
  if (w <= 0 || h <= 0 || c < 1 || c > 4 || static_cast<double>(w) * h > double(1 << 28))
    throw InputError("", "image",
                     "impossible image size " + std::to_string(w) + "x" + std::to_string(h) + "x" + std::to_string(c));
  data.assign(static_cast<std::size_t>(w) * h * c, fill);
}

void Image::set(int x, int y, Color c) {
  if (x < 0 || y < 0 || x >= width || y >= height) return;
  float* p = &data[index(x, y)];
  if (channels <= 2) {
    p[0] = (c.r + c.g + c.b) / 3.0f;
    if (channels == 2) p[1] = 1.0f;
  } else {
    p[0] = c.r, p[1] = c.g, p[2] = c.b;
    if (channels == 4) p[3] = 1.0f;
  }
}

Color Image::rgb(int x, int y) const {
  const float* p = &data[index(x, y)];
  if (channels <= 2) return {p[0], p[0], p[0]};
  return {p[0], p[1], p[2]};
}

// ---- colour ------------------------------------------------------------------------------------

namespace {

// Eleven samples (t = 0, 0.1, ..., 1) of each map, interpolated linearly: close enough to the
// published perceptually uniform maps for pictures, and small enough to read.
const Color kViridis[11] = {{0.267f, 0.005f, 0.329f}, {0.283f, 0.141f, 0.458f}, {0.254f, 0.265f, 0.530f},
                            {0.207f, 0.372f, 0.553f}, {0.164f, 0.471f, 0.558f}, {0.128f, 0.567f, 0.551f},
                            {0.135f, 0.659f, 0.518f}, {0.267f, 0.749f, 0.441f}, {0.478f, 0.821f, 0.318f},
                            {0.741f, 0.873f, 0.150f}, {0.993f, 0.906f, 0.144f}};
const Color kMagma[11] = {{0.001f, 0.000f, 0.014f}, {0.080f, 0.054f, 0.210f}, {0.232f, 0.060f, 0.437f},
                          {0.390f, 0.100f, 0.502f}, {0.550f, 0.161f, 0.506f}, {0.716f, 0.215f, 0.475f},
                          {0.868f, 0.288f, 0.409f}, {0.967f, 0.439f, 0.360f}, {0.994f, 0.624f, 0.427f},
                          {0.995f, 0.812f, 0.573f}, {0.987f, 0.991f, 0.750f}};
// Moreland's cool-warm: blue -> light gray -> red.
const Color kDiverging[5] = {{0.230f, 0.299f, 0.754f},
                             {0.552f, 0.690f, 0.996f},
                             {0.865f, 0.865f, 0.865f},
                             {0.958f, 0.603f, 0.482f},
                             {0.706f, 0.016f, 0.150f}};

Color lerp_table(const Color* table, int n, double t) {
  const double u = t * (n - 1);
  const int i = std::clamp(static_cast<int>(std::floor(u)), 0, n - 2);
  const float f = static_cast<float>(u - i);
  const Color a = table[i], b = table[i + 1];
  return {a.r + f * (b.r - a.r), a.g + f * (b.g - a.g), a.b + f * (b.b - a.b)};
}

}  // namespace

const char* to_string(ColorMap map) {
  switch (map) {
    case ColorMap::Viridis:
      return "viridis";
    case ColorMap::Magma:
      return "magma";
    case ColorMap::Diverging:
      return "diverging";
    case ColorMap::Gray:
      return "gray";
  }
  return "viridis";
}

ColorMap color_map_from_string(const std::string& text) {
  for (ColorMap m : {ColorMap::Viridis, ColorMap::Magma, ColorMap::Diverging, ColorMap::Gray})
    if (text == to_string(m)) return m;
  throw InputError("", "colour map", "unknown colour map '" + text + "' (viridis, magma, diverging or gray)");
}

Color color_at(ColorMap map, double t) {
  if (!(t == t)) return {0, 0, 0};
  t = std::clamp(t, 0.0, 1.0);
  switch (map) {
    case ColorMap::Viridis:
      return lerp_table(kViridis, 11, t);
    case ColorMap::Magma:
      return lerp_table(kMagma, 11, t);
    case ColorMap::Diverging:
      return lerp_table(kDiverging, 5, t);
    case ColorMap::Gray:
      break;
  }
  const float g = static_cast<float>(t);
  return {g, g, g};
}

Image colorize(const float* values, int width, int height, ColorMap map, double lo, double hi, bool log) {
  Image out(width, height, 3);
  const bool use_log = log && lo > 0 && hi > 0;
  const double a = use_log ? std::log10(lo) : lo, b = use_log ? std::log10(hi) : hi;
  const double span = b > a ? b - a : 1.0;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const double v = values[static_cast<std::size_t>(y) * width + x];
      double t;
      if (use_log)
        t = v > 0 ? (std::log10(v) - a) / span : 0.0;
      else
        t = (v - a) / span;
      out.set(x, y, color_at(map, t));
    }
  return out;
}

float srgb_encode(float v) {
  if (!(v > 0)) return 0.0f;
  if (v >= 1) return 1.0f;
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

float srgb_decode(float v) {
  if (!(v > 0)) return 0.0f;
  if (v >= 1) return 1.0f;
  return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

// ---- drawing -----------------------------------------------------------------------------------

void fill_rect(Image& image, int x, int y, int w, int h, Color color) {
  const int x0 = std::max(x, 0), y0 = std::max(y, 0);
  const int x1 = std::min(x + w, image.width), y1 = std::min(y + h, image.height);
  for (int yy = y0; yy < y1; ++yy)
    for (int xx = x0; xx < x1; ++xx) image.set(xx, yy, color);
}

void draw_rect(Image& image, int x, int y, int w, int h, Color color) {
  fill_rect(image, x, y, w, 1, color);
  fill_rect(image, x, y + h - 1, w, 1, color);
  fill_rect(image, x, y, 1, h, color);
  fill_rect(image, x + w - 1, y, 1, h, color);
}

void draw_line(Image& image, int x0, int y0, int x1, int y1, Color color, int thickness) {
  const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0);
  const int sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
  const int t0 = (thickness - 1) / 2;
  int err = dx + dy;
  for (;;) {
    fill_rect(image, x0 - t0, y0 - t0, thickness, thickness, color);
    if (x0 == x1 && y0 == y1) break;
    const int e2 = 2 * err;
    if (e2 >= dy) err += dy, x0 += sx;
    if (e2 <= dx) err += dx, y0 += sy;
  }
}

void draw_text(Image& image, int x, int y, const std::string& text, Color color, int scale) {
  scale = std::max(scale, 1);
  int cx = x, cy = y;
  for (char c : text) {
    if (c == '\n') {
      cx = x;
      cy += font::kCellHeight * scale;
      continue;
    }
    const unsigned char* rows = font::glyph(c);
    for (int r = 0; r < font::kGlyphHeight; ++r)
      for (int col = 0; col < font::kGlyphWidth; ++col)
        if (rows[r] & (0x10 >> col)) fill_rect(image, cx + col * scale, cy + r * scale, scale, scale, color);
    cx += font::kCellWidth * scale;
  }
}

int text_width(const std::string& text, int scale) {
  int widest = 0, line = 0;
  for (char c : text) {
    if (c == '\n') {
      widest = std::max(widest, line);
      line = 0;
    } else {
      ++line;
    }
  }
  widest = std::max(widest, line);
  return widest * font::kCellWidth * std::max(scale, 1);
}

int text_height(const std::string& text, int scale) {
  const int lines = 1 + static_cast<int>(std::count(text.begin(), text.end(), '\n'));
  return lines * font::kCellHeight * std::max(scale, 1);
}

void paste(Image& dst, const Image& src, int x, int y) {
  for (int sy = 0; sy < src.height; ++sy) {
    const int dy = y + sy;
    if (dy < 0 || dy >= dst.height) continue;
    for (int sx = 0; sx < src.width; ++sx) {
      const int dx = x + sx;
      if (dx < 0 || dx >= dst.width) continue;
      if (src.channels == dst.channels) {
        std::copy_n(&src.data[src.index(sx, sy)], src.channels, &dst.data[dst.index(dx, dy)]);
      } else {
        dst.set(dx, dy, src.rgb(sx, sy));
      }
    }
  }
}

Image upscale(const Image& image, int factor) {
  if (factor <= 1) return image;
  Image out(image.width * factor, image.height * factor, image.channels);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      std::copy_n(&image.data[image.index(x / factor, y / factor)], image.channels, &out.data[out.index(x, y)]);
  return out;
}

}  // namespace lucent
