// Pictures: a float image value type, PNG and plain-EXR files, colour maps, and the drawing
// helpers lucent uses for what people look at rather than read (F/H contact sheets, maps with
// colour bars, profiles, renderings side by side, plots). Text uses a built-in 5x7 bitmap font,
// so no font file is needed.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include "lucent/export.hpp"
#include "lucent/io.hpp"

LUCENT_API_BEGIN
namespace lucent {

/// An RGB colour of a picture (linear or display-encoded values, as the context says).
struct Color {
  float r = 0, g = 0, b = 0;
};

/// Row-major float image, top row first, channels interleaved (1 = gray, 2 = gray+alpha,
/// 3 = RGB, 4 = RGBA).
struct Image {
  int width = 0, height = 0, channels = 3;
  std::vector<float> data;

  Image() = default;
  /// Throws InputError for non-positive sizes, channels outside 1..4, or more than 2^28 pixels.
  Image(int width, int height, int channels = 3, float fill = 0.0f);
  std::size_t index(int x, int y, int c = 0) const { return (static_cast<std::size_t>(y) * width + x) * channels + c; }
  float& at(int x, int y, int c = 0) { return data[index(x, y, c)]; }
  float at(int x, int y, int c = 0) const { return data[index(x, y, c)]; }
  bool empty() const { return data.empty(); }
  /// Sets pixel (x, y) to `c` (gray images take the mean; alpha, when present, becomes 1).
  /// Pixels outside the image are ignored.
  void set(int x, int y, Color c);
  Color rgb(int x, int y) const;
};

// ---- files -------------------------------------------------------------------------------------

struct PngOptions {
  int bits = 8;           ///< 8 or 16 bits per sample
  bool srgb = true;       ///< encode linear values with the sRGB curve; false: store values as they are
  double exposure = 1.0;  ///< values are multiplied by this first
};

/// Writes `image` as PNG (gray, gray+alpha, RGB or RGBA as its channels say), values clamped to
/// [0, 1] after exposure and encoding, atomically (temp file + rename; an existing file is left
/// as it was on failure). Throws InputError naming the file; NaN is written as 0.
void write_png(const std::string& path, const Image& image, const PngOptions& options = {});

struct PngReadOptions {
  bool decode_srgb = false;  ///< undo the sRGB curve (for photographs); false: stored values / (2^bits - 1)
  /// Largest image accepted, in pixels (a file claiming more is refused before allocating).
  std::size_t max_pixels = std::size_t(1) << 28;
};

/// Reads an 8- or 16-bit PNG of any colour type (palette and low bit depths are expanded) with
/// the channels it stores (1-4). Values are stored / (2^bits - 1), so 16-bit files round-trip
/// exactly through write_png(..., {16, false}). Throws InputError naming the file for a missing,
/// non-PNG, truncated or oversized file.
Image read_png(const std::string& path, const PngReadOptions& options = {});

/// Writes a plain EXR image (float, ZIP): channels Y (1), Y+A (2), R,G,B (3), R,G,B,A (4), with
/// `attributes` in the header, atomically. Throws InputError naming the file (NaN/Inf refused).
void write_exr_image(const std::string& path, const Image& image, const Attributes& attributes = {});

/// Reads an EXR image's R,G,B(,A) channels, or Y(,A) when it has no R: float values as stored,
/// except negatives, which are clamped to 0 and counted in one line appended to `*warnings`.
/// Throws InputError naming the file (also for NaN/Inf, naming the pixel and channel).
Image read_exr_image(const std::string& path, Attributes* attributes = nullptr,
                     std::vector<std::string>* warnings = nullptr);

// ---- colour ------------------------------------------------------------------------------------

enum class ColorMap {
  Viridis,    ///< perceptually uniform, dark blue -> yellow (default for magnitudes)
  Magma,      ///< perceptually uniform, black -> light yellow (for log-scaled profiles)
  Diverging,  ///< blue -> white -> red, for signed differences (0 maps to t = 0.5)
  Gray,
};
const char* to_string(ColorMap map);
/// "viridis", "magma", "diverging", "gray"; throws InputError otherwise.
ColorMap color_map_from_string(const std::string& text);

/// Display colour (sRGB-encoded, in [0, 1]) of `t` in [0, 1] (clamped; NaN gives black).
Color color_at(ColorMap map, double t);

/// Maps `values` (width x height, row-major, top row first) through `map` between lo and hi
/// (log10 scale when `log`: values <= 0 or below lo clamp to the low end) into a display-encoded
/// RGB image: write it with PngOptions{8, false}.
Image colorize(const float* values, int width, int height, ColorMap map, double lo, double hi, bool log = false);

/// sRGB encoding of a linear value (clamped to [0, 1]) and its inverse.
float srgb_encode(float linear);
float srgb_decode(float encoded);

// ---- drawing (all coordinates in pixels, clipped to the image) --------------------------------

/// Text in the built-in 5x7 font (ASCII 32-126; other bytes draw as '?'), each glyph cell 6x8
/// pixels times `scale`; (x, y) is the top-left corner. '\n' starts a new line.
void draw_text(Image& image, int x, int y, const std::string& text, Color color, int scale = 1);
/// Width and height in pixels of draw_text()'s output.
int text_width(const std::string& text, int scale = 1);
int text_height(const std::string& text, int scale = 1);

void fill_rect(Image& image, int x, int y, int width, int height, Color color);
/// A 1-pixel line (Bresenham), `thickness` pixels wide.
void draw_line(Image& image, int x0, int y0, int x1, int y1, Color color, int thickness = 1);
void draw_rect(Image& image, int x, int y, int width, int height, Color color);
/// Copies `src` into `dst` with its top-left corner at (x, y); channel counts may differ (gray
/// is expanded, alpha dropped).
void paste(Image& dst, const Image& src, int x, int y);
/// Nearest-neighbour magnification by an integer factor (small F/H images become visible).
Image upscale(const Image& image, int factor);

/// A vertical colour bar `height` pixels tall with ticks labelled at lo, hi and between (log
/// decades when `log`), and an optional label above: a display-encoded RGB image.
Image colorbar(int height, ColorMap map, double lo, double hi, bool log = false, const std::string& label = {},
               Color background = {1, 1, 1});

/// `image` with `caption` centred above it (display-encoded RGB result).
Image captioned(const Image& image, const std::string& caption, Color background = {1, 1, 1}, int scale = 1);
/// Images side by side (tops aligned), `gap` pixels apart.
Image hstack(const std::vector<Image>& images, int gap = 4, Color background = {1, 1, 1});
/// Images stacked vertically (left aligned).
Image vstack(const std::vector<Image>& images, int gap = 4, Color background = {1, 1, 1});
/// A contact sheet: `columns` per row, each cell as large as the largest image.
Image grid(const std::vector<Image>& images, int columns, int gap = 4, Color background = {1, 1, 1});

/// A line plot (x/y axes with ticks, one polyline per series, a legend) as a display-encoded RGB
/// image, for benchmark and error curves. log_x / log_y use decades.
struct PlotSeries {
  std::string name;
  std::vector<double> x, y;
  Color color{0.12f, 0.47f, 0.71f};
  bool markers = true;
};
struct PlotOptions {
  int width = 640, height = 420;
  std::string title, x_label, y_label;
  bool log_x = false, log_y = false;
};
Image plot(const std::vector<PlotSeries>& series, const PlotOptions& options = {});

}  // namespace lucent
LUCENT_API_END
