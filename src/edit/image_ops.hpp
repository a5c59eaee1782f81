// Image operations on single-channel W x H float textures (F.t and H.t images): a gaussian blur
// normalised at the image edges, and resampling with mirrored tiling at a scale (donor textures).
#pragma once
#include <vector>

namespace lucent::edit {

/// Separable gaussian blur (radius ceil(3 sigma)); the weights are renormalised over the pixels
/// inside the image, so the edges neither darken nor brighten. sigma == 0 returns the input.
std::vector<float> gaussian_blur(const std::vector<float>& img, int W, int H, double sigma);

/// Index of pixel k in a mirrored tiling of n pixels: 0 1 .. n-1 n-1 .. 1 0 0 1 ...
int mirror_index(long long k, int n);

/// Samples `img` (Wi x Hi) bilinearly at ((x + 0.5) scale - 0.5, (y + 0.5) scale - 0.5) for every
/// pixel of a Wo x Ho output, the input tiled by mirroring (continuous across the seams). When
/// scale == 1 and the sizes agree the output equals the input exactly.
std::vector<float> resample_mirrored(const std::vector<float>& img, int Wi, int Hi, int Wo, int Ho, double scale);

}  // namespace lucent::edit
