#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "core/error.h"
#include "generator/image_io.h"

namespace csrd {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir() {
  const fs::path d = fs::temp_directory_path() / ("csrd_render_io_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

RenderedView pattern_view(int w, int h) {
  RenderedView v;
  v.width = w;
  v.height = h;
  for (int i = 0; i < w * h; ++i) {
    v.rgb.push_back(static_cast<uint8_t>(i * 7));
    v.rgb.push_back(static_cast<uint8_t>(i * 13));
    v.rgb.push_back(static_cast<uint8_t>(255 - i));
    v.depth.push_back(i % 5 == 0 ? std::numeric_limits<float>::infinity() : 0.125f + 0.37f * i);
    v.ids.push_back(static_cast<uint16_t>(i % 3 == 0 ? 0 : (i * 977) % 65536));
  }
  v.ids[1] = 65535;
  return v;
}

TEST(ImageIo, RoundTripsPngExrAndIds) {
  const fs::path dir = temp_dir();
  const RenderedView v = pattern_view(37, 23);
  write_view_images(v, dir / "rgb.png", dir / "depth.exr", dir / "ids.png", 92);
  std::vector<uint8_t> rgb;
  std::vector<float> depth;
  std::vector<uint16_t> ids;
  ImageSize s = read_rgb_image(dir / "rgb.png", rgb);
  EXPECT_EQ(s.width, 37);
  EXPECT_EQ(s.height, 23);
  EXPECT_EQ(rgb, v.rgb);
  s = read_depth_exr(dir / "depth.exr", depth);
  ASSERT_EQ(depth.size(), v.depth.size());
  for (size_t i = 0; i < depth.size(); ++i) {
    if (std::isinf(v.depth[i]))
      EXPECT_TRUE(std::isinf(depth[i]) && depth[i] > 0) << i;
    else
      EXPECT_EQ(depth[i], v.depth[i]) << i;
  }
  read_ids_png(dir / "ids.png", ids);
  EXPECT_EQ(ids, v.ids);
  // No temporary files are left behind.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 3);
  fs::remove_all(dir);
}

TEST(ImageIo, WritesJpegWithQuality) {
  const fs::path dir = temp_dir();
  RenderedView v = pattern_view(64, 48);
  write_view_images(v, dir / "low.jpg", {}, {}, 20);
  write_view_images(v, dir / "high.jpg", {}, {}, 98);
  EXPECT_LT(fs::file_size(dir / "low.jpg"), fs::file_size(dir / "high.jpg"));
  std::vector<uint8_t> rgb;
  const ImageSize s = read_rgb_image(dir / "high.jpg", rgb);
  EXPECT_EQ(s.width, 64);
  EXPECT_EQ(rgb.size(), v.rgb.size());
  fs::remove_all(dir);
}

TEST(ImageIo, ClearErrors) {
  const fs::path dir = temp_dir();
  const RenderedView v = pattern_view(8, 8);
  EXPECT_THROW(write_view_images(v, dir / "rgb.bmp", {}, {}, 92), InputError);
  EXPECT_THROW(write_view_images(v, dir / "missing" / "rgb.png", {}, {}, 92), InputError);
  RenderedView no_rgb = v;
  no_rgb.rgb.clear();
  try {
    write_view_images(no_rgb, dir / "rgb.png", {}, {}, 92);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), (dir / "rgb.png").string());
  }
  std::vector<float> depth;
  EXPECT_THROW(read_depth_exr(dir / "nothing.exr", depth), InputError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace csrd
