// Image files of a rendered view through OpenImageIO: RGB as JPEG or PNG, depth as a
// one-channel float32 EXR (range in meters, +inf = sky), subject ids as a one-channel
// 16-bit PNG. Encoded in memory and written with write_file_atomic (core/atomic_file.h), so
// an interrupted run never leaves a truncated image under the final name.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "generator/renderer.h"

namespace csrd {

// Writes the three images of a view; an empty path skips that image. The RGB format
// follows the extension (.jpg/.jpeg or .png). Throws InputError naming the file on any
// failure (unknown extension, missing folder, no space, empty buffer).
void write_view_images(const RenderedView& view, const std::filesystem::path& rgb_path,
                       const std::filesystem::path& depth_path,
                       const std::filesystem::path& ids_path, int jpeg_quality);

void write_rgb_image(const std::filesystem::path& path, int width, int height,
                     const std::vector<uint8_t>& rgb, int jpeg_quality);
void write_depth_exr(const std::filesystem::path& path, int width, int height,
                     const std::vector<float>& depth);
void write_ids_png(const std::filesystem::path& path, int width, int height,
                   const std::vector<uint16_t>& ids);

// Readers (for tests, exporters and consistency checks); throw InputError on failure
// or when the file does not hold the expected channel count.
struct ImageSize {
  int width = 0, height = 0;
};
ImageSize read_rgb_image(const std::filesystem::path& path, std::vector<uint8_t>& rgb);
ImageSize read_depth_exr(const std::filesystem::path& path, std::vector<float>& depth);
ImageSize read_ids_png(const std::filesystem::path& path, std::vector<uint16_t>& ids);

}  // namespace csrd
