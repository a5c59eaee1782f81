// Pictures of `lucent view` (view_pictures.hpp): contact sheets, maps, profiles, before/after.
// All composition uses the shared drawing helpers of lucent/image.hpp.
#include "view_pictures.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

namespace lucent::cli {

namespace {

const char* const kRGB[kChannels] = {"R", "G", "B"};

std::vector<float> to_float(const std::vector<double>& v) {
  return std::vector<float>(v.begin(), v.end());
}

// One W x H plane through a colour map, magnified, with a caption.
Image panel(const std::vector<float>& v, int W, int H, ColorMap map, double lo, double hi, bool log,
            const std::string& caption, int scale) {
  return captioned(upscale(colorize(v.data(), W, H, map, lo, hi, log), scale), caption);
}

void range_of(const std::vector<float>& v, double& lo, double& hi) {
  for (float x : v) {
    lo = std::min(lo, double(x));
    hi = std::max(hi, double(x));
  }
}

Image titled(const Image& body, const std::string& title) {
  if (title.empty()) return body;
  return vstack({captioned(Image(1, 1, 3, 1.0f), title, {1, 1, 1}, 2), body}, 6);
}

// Profile window of point i, (2R+1)^2 values, from a table [i][k].
std::vector<float> window_of(const std::vector<float>& table, int i, int K) {
  return std::vector<float>(table.begin() + std::ptrdiff_t(i) * K, table.begin() + std::ptrdiff_t(i + 1) * K);
}

}  // namespace

int view_scale(int W, int H, int min_side) {
  const int side = std::max(W, H);
  return std::clamp((min_side + side - 1) / std::max(side, 1), 1, 8);
}

Image fh_sheet(const Model& m, int c, int max_terms, const std::string& title) {
  const int W = m.width(), H = m.height(), T = std::min(m.terms(), max_terms), s = view_scale(W, H, 128);
  std::vector<Image> cells;
  for (int row = 0; row < 2; ++row)
    for (int t = 0; t < T; ++t) {
      std::vector<float> v(std::size_t(m.points()));
      for (int i = 0; i < m.points(); ++i) v[std::size_t(i)] = row == 0 ? m.factors(c).f(i, t) : m.factors(c).h(t, i);
      // Scaled to the 99th percentile: a few bright outliers would otherwise leave the image dark.
      std::vector<float> sorted = v;
      const std::size_t q = std::min(sorted.size() - 1, sorted.size() * 99 / 100);
      std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(q), sorted.end());
      const double hi = sorted[q];
      cells.push_back(panel(v, W, H, ColorMap::Gray, 0, hi > 0 ? hi : 1, false,
                            fmt::format("{}.{} (white {:.3g})", row == 0 ? "F" : "H", t, hi), s));
    }
  const int columns = std::min(T, 8);
  // F rows first, then H rows: pad the F block to whole rows.
  std::vector<Image> ordered;
  const int rows_per_block = (T + columns - 1) / columns;
  for (int block = 0; block < 2; ++block)
    for (int n = 0; n < rows_per_block * columns; ++n)
      ordered.push_back(n < T ? cells[std::size_t(block * T + n)] : Image(1, 1, 3, 1.0f));
  return titled(grid(ordered, columns, 6), title);
}

Image maps_sheet(const Model& m, const std::string& title) {
  const AppearanceMaps maps = appearance_maps(m);
  const int W = m.width(), H = m.height(), s = view_scale(W, H, 160);
  std::vector<Image> rows;
  for (int which = 0; which < 2; ++which) {
    double lo = 1e300, hi = -1e300;
    std::array<std::vector<float>, kChannels> v;
    for (int c = 0; c < kChannels; ++c) {
      v[std::size_t(c)] = to_float(which == 0 ? maps.albedo[std::size_t(c)] : maps.range_mm[std::size_t(c)]);
      range_of(v[std::size_t(c)], lo, hi);
    }
    if (!(hi > lo)) hi = lo + 1e-6;
    std::vector<Image> cells;
    for (int c = 0; c < kChannels; ++c)
      cells.push_back(panel(v[std::size_t(c)], W, H, ColorMap::Viridis, lo, hi, false,
                            fmt::format("{} {}", which == 0 ? "albedo A" : "range mu", kRGB[c]), s));
    const int bar_h = cells.front().height - 12;
    cells.push_back(colorbar(bar_h, ColorMap::Viridis, lo, hi, false, which == 0 ? "A_x" : "mu_x mm"));
    rows.push_back(hstack(cells, 8));
  }
  return titled(vstack(rows, 10), title);
}

Image profiles_sheet(const std::vector<const Model*>& models, const std::vector<std::string>& names,
                     const Sample* sample, const std::vector<ViewPoint>& points, int c) {
  const Model& m0 = *models.front();
  const int K = m0.window().size(), side = 2 * m0.radius() + 1, W = m0.width();
  const int s = std::clamp(210 / side, 2, 12);
  std::vector<std::vector<float>> tables;
  for (const Model* m : models) tables.push_back(profile_table(*m, c));
  // Measured profile P_x(d) = R_s(x, x + d) = (R_d(x, x+d) + R_d(x+d, x)) / 2 (the fit's target).
  std::vector<std::vector<std::vector<float>>> wins(points.size());
  double hi = 0;
  for (std::size_t p = 0; p < points.size(); ++p) {
    const int i = points[p].y * W + points[p].x;
    if (sample) {
      std::vector<float> w(static_cast<std::size_t>(K), 0.0f);
      for (int k = 0; k < K; ++k) {
        const int o = sample->exit_point(i, k);
        if (o >= 0) w[std::size_t(k)] = 0.5f * (sample->at(c, i, k) + sample->at(c, o, sample->window().mirror(k)));
      }
      wins[p].push_back(w);
    }
    for (const auto& t : tables) wins[p].push_back(window_of(t, i, K));
    for (const auto& w : wins[p]) hi = std::max(hi, double(*std::max_element(w.begin(), w.end())));
  }
  if (!(hi > 0)) hi = 1;
  const double lo = hi * 1e-4;
  std::vector<Image> rows;
  for (std::size_t p = 0; p < points.size(); ++p) {
    std::vector<Image> cells;
    std::size_t n = 0;
    if (sample) cells.push_back(panel(wins[p][n++], side, side, ColorMap::Magma, lo, hi, true, "measured", s));
    for (std::size_t mdl = 0; mdl < models.size(); ++mdl)
      cells.push_back(panel(wins[p][n++], side, side, ColorMap::Magma, lo, hi, true, names[mdl], s));
    const std::string text = fmt::format("({}, {})", points[p].x, points[p].y);
    Image label(text_width(text, 2) + 8, cells.front().height, 3, 1.0f);
    draw_text(label, 4, cells.front().height / 2 - 8, text, {0, 0, 0}, 2);
    cells.insert(cells.begin(), label);
    rows.push_back(hstack(cells, 6));
  }
  Image body = vstack(rows, 6);
  const Image bar = colorbar(body.height - 20, ColorMap::Magma, lo, hi, true, "1/mm^2");
  return titled(hstack({body, bar}, 10), fmt::format("P_x(d), channel {}, window {}x{}", kRGB[c], side, side));
}

Image lit_image(const Model& m, int period, double white) {
  std::vector<float> E(std::size_t(m.points()));
  for (int i = 0; i < m.points(); ++i)
    E[std::size_t(i)] = (i % m.width()) / std::max(1, period / 2) % 2 == 0 ? 1.0f : 0.0f;
  const auto L = relight(m, E);
  Image out(m.width(), m.height(), 3);
  for (int i = 0; i < m.points(); ++i)
    for (int c = 0; c < kChannels; ++c)
      out.data[std::size_t(i) * 3 + std::size_t(c)] =
          srgb_encode(static_cast<float>(L[std::size_t(c)][std::size_t(i)] / white));
  return out;
}

namespace {

// A_x of the three channels as a colour picture, white = `white`.
Image albedo_rgb(const AppearanceMaps& m, double white) {
  Image out(m.width, m.height, 3);
  for (int i = 0; i < m.width * m.height; ++i)
    for (int c = 0; c < kChannels; ++c)
      out.data[std::size_t(i) * 3 + std::size_t(c)] =
          srgb_encode(static_cast<float>(m.albedo[std::size_t(c)][std::size_t(i)] / white));
  return out;
}

std::vector<float> mean_range(const AppearanceMaps& m) {
  std::vector<float> v(m.range_mm[0].size());
  for (std::size_t i = 0; i < v.size(); ++i)
    v[i] = static_cast<float>((m.range_mm[0][i] + m.range_mm[1][i] + m.range_mm[2][i]) / 3);
  return v;
}

}  // namespace

Image before_after_sheet(const Model& before, const Model& after, int /*c*/, int period, const std::string& title) {
  const AppearanceMaps a = appearance_maps(before), b = appearance_maps(after);
  const int W = before.width(), H = before.height(), s = view_scale(W, H, 192);
  std::vector<Image> rows;
  double white = 0;
  for (const auto& ch : a.albedo)
    for (double v : ch) white = std::max(white, v);
  if (!(white > 0)) white = 1;
  rows.push_back(hstack({captioned(upscale(albedo_rgb(a, white), s), "before: albedo (RGB)"),
                         captioned(upscale(albedo_rgb(b, white), s), "after: albedo (RGB)")},
                        8));
  const auto va = mean_range(a), vb = mean_range(b);
  double lo = 1e300, hi = -1e300;
  range_of(va, lo, hi);
  range_of(vb, lo, hi);
  if (!(hi > lo)) hi = lo + 1e-6;
  Image pa = panel(va, W, H, ColorMap::Viridis, lo, hi, false, "before: range (mean of R, G, B)", s);
  Image pb = panel(vb, W, H, ColorMap::Viridis, lo, hi, false, "after: range (mean of R, G, B)", s);
  rows.push_back(hstack({pa, pb, colorbar(pa.height - 12, ColorMap::Viridis, lo, hi, false, "mu mm")}, 8));
  // Lit by stripes, one exposure for both (the brightest of "before" under uniform light is white).
  std::vector<float> E(std::size_t(before.points()), 1.0f);
  double lit_white = 0;
  for (const auto& ch : relight(before, E))
    for (float v : ch) lit_white = std::max(lit_white, double(v));
  if (!(lit_white > 0)) lit_white = 1;
  rows.push_back(hstack({captioned(upscale(lit_image(before, period, lit_white), s), "before: lit by stripes"),
                         captioned(upscale(lit_image(after, period, lit_white), s), "after: lit by stripes")},
                        8));
  return titled(vstack(rows, 10), title);
}

}  // namespace lucent::cli
