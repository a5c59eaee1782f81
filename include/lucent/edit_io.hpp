// Files of the editor (docs/editing.md "Files"): texture folders (every F.t, H.t, the albedo and
// range maps as EXR and 16-bit PNG with a JSON sidecar of scales, for paint tools) and selection
// mask images. Readers validate everything and name the file and place of every problem.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "lucent/export.hpp"
#include "lucent/textures.hpp"

LUCENT_API_BEGIN
namespace lucent {

/// Version of the texture folder format (textures.json "version").
constexpr int kTextureFolderVersion = 1;

/// Writes `tex` into `dir` (which must exist): <name>.exr (float RGB, the values), <name>.png
/// (16-bit linear RGB, value / scale per channel, scale = the channel's largest value) and
/// textures.json listing every image with its scale, written last. `stage(path)` maps each file
/// to the path to write it to (OutputSet staging; identity when empty).
void write_texture_folder(const std::string& dir, const TextureSet& tex,
                          const std::function<std::string(const std::string&)>& stage = {});

/// The file names write_texture_folder() writes for `tex` (relative to the folder).
std::vector<std::string> texture_folder_files(const TextureSet& tex);

/// Reads a texture folder back for a model of width x height points and `terms` terms, from the
/// EXR files (format "exr") or the PNG files ("png"). Validates the sidecar (JSON, format,
/// version, sizes and terms against the model, every image listed once with a positive finite
/// scale per channel), every image (present, readable, W x H, RGB, no NaN/Inf). Negative EXR
/// values are clamped to 0 with a counted warning in `*warnings`. The set's tolerance_scale is 0
/// for EXR and 0.6 of a step of the PNG's bit depth for PNG (so an unchanged PNG comes back exactly). Throws InputError
/// naming the file.
TextureSet read_texture_folder(const std::string& dir, const std::string& format, int width, int height, int terms,
                               std::vector<std::string>* warnings = nullptr);

/// A selection mask: a PNG (8/16-bit, any colour type: the mean of its colour channels, alpha
/// ignored) or EXR (Y, or the mean of R, G, B) image of width x height pixels with values in
/// [0, 1]. Throws InputError naming the file for another size, a value outside [0, 1] (EXR), or
/// an unreadable file.
std::vector<float> read_mask(const std::string& path, int width, int height);

}  // namespace lucent
LUCENT_API_END
