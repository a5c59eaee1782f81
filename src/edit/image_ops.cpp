// Texture image operations for the editor: normalised separable gaussian blur and mirrored
// bilinear resampling (edit/image_ops.hpp).
#include "edit/image_ops.hpp"

#include <cmath>
#include <cstdlib>

namespace lucent::edit {

namespace {

// One pass along rows (stride 1, count n) of `lines` lines of length n, weights renormalised.
void blur_pass(const float* in, float* out, int n, int lines, long long step, long long line_step,
               const std::vector<double>& k) {
  const int r = static_cast<int>(k.size()) - 1;
  for (int l = 0; l < lines; ++l) {
    const float* src = in + l * line_step;
    float* dst = out + l * line_step;
    for (int x = 0; x < n; ++x) {
      double s = 0, w = 0;
      for (int j = -r; j <= r; ++j) {
        const int xx = x + j;
        if (xx < 0 || xx >= n) continue;
        const double kw = k[std::size_t(std::abs(j))];
        s += kw * src[xx * step];
        w += kw;
      }
      dst[x * step] = static_cast<float>(s / w);
    }
  }
}

}  // namespace

std::vector<float> gaussian_blur(const std::vector<float>& img, int W, int H, double sigma) {
  if (!(sigma > 0)) return img;
  const int r = std::max(1, static_cast<int>(std::ceil(3 * sigma)));
  std::vector<double> k(std::size_t(r) + 1);
  for (int j = 0; j <= r; ++j) k[std::size_t(j)] = std::exp(-0.5 * j * j / (sigma * sigma));
  std::vector<float> tmp(img.size()), out(img.size());
  blur_pass(img.data(), tmp.data(), W, H, 1, W, k);  // along x
  blur_pass(tmp.data(), out.data(), H, W, W, 1, k);  // along y
  return out;
}

int mirror_index(long long k, int n) {
  const long long p = 2LL * n;
  long long m = k % p;
  if (m < 0) m += p;
  return static_cast<int>(m < n ? m : p - 1 - m);
}

std::vector<float> resample_mirrored(const std::vector<float>& img, int Wi, int Hi, int Wo, int Ho, double scale) {
  std::vector<float> out(std::size_t(Wo) * Ho);
  for (int y = 0; y < Ho; ++y) {
    const double v = (y + 0.5) * scale - 0.5;
    const double fy = std::floor(v), ty = v - fy;
    const int y0 = mirror_index(static_cast<long long>(fy), Hi), y1 = mirror_index(static_cast<long long>(fy) + 1, Hi);
    for (int x = 0; x < Wo; ++x) {
      const double u = (x + 0.5) * scale - 0.5;
      const double fx = std::floor(u), tx = u - fx;
      const int x0 = mirror_index(static_cast<long long>(fx), Wi),
                x1 = mirror_index(static_cast<long long>(fx) + 1, Wi);
      auto at = [&](int xx, int yy) { return double(img[std::size_t(yy) * Wi + xx]); };
      double s = (1 - tx) * at(x0, y0);
      if (tx != 0) s += tx * at(x1, y0);
      double s1 = 0;
      if (ty != 0) {
        s1 = (1 - tx) * at(x0, y1);
        if (tx != 0) s1 += tx * at(x1, y1);
      }
      out[std::size_t(y) * Wo + x] = static_cast<float>((1 - ty) * s + ty * s1);
    }
  }
  return out;
}

}  // namespace lucent::edit
