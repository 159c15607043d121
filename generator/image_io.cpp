#include "generator/image_io.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <string>

#include "core/atomic_file.h"
#include "core/error.h"

namespace csrd {

namespace {

namespace fs = std::filesystem;

std::string lower_extension(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext;
}

// Encodes into memory (OpenImageIO picks the format from the extension), then one
// atomic write: every image goes through the same errno-checked write path as JSON.
void write_atomic(const fs::path& path, const OIIO::ImageSpec& spec, OIIO::TypeDesc data_type,
                  const void* data) {
  auto out = OIIO::ImageOutput::create(path.string());
  if (!out)
    throw InputError(path.string(), "", "cannot write this image format: " + OIIO::geterror());
  CSRD_CHECK(out->supports("ioproxy"), "OpenImageIO cannot encode " + path.string() + " to memory");
  std::vector<unsigned char> encoded;
  OIIO::Filesystem::IOVecOutput proxy(encoded);
  if (!out->set_ioproxy(&proxy) || !out->open(path.string(), spec))
    throw InputError(path.string(), "", "cannot encode the image: " + out->geterror());
  const bool ok = out->write_image(data_type, data);
  const std::string write_err = ok ? std::string() : out->geterror();
  const bool closed = out->close();
  const std::string close_err = closed ? std::string() : out->geterror();
  out.reset();
  if (!ok || !closed)
    throw InputError(path.string(), "", "encoding the image failed: " + write_err + close_err);
  write_file_atomic(path, std::string(encoded.begin(), encoded.end()));
}

void check_buffer(const fs::path& path, int width, int height, size_t size, int channels) {
  if (width <= 0 || height <= 0 || size != static_cast<size_t>(width) * height * channels)
    throw InputError(path.string(), "",
                     "image buffer of " + std::to_string(size) + " values does not match " +
                         std::to_string(width) + "x" + std::to_string(height) + "x" +
                         std::to_string(channels));
}

template <typename T>
ImageSize read_image(const fs::path& path, int channels, OIIO::TypeDesc type,
                     std::vector<T>& data) {
  auto in = OIIO::ImageInput::open(path.string());
  if (!in) throw InputError(path.string(), "", "cannot read the image: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.nchannels != channels) {
    throw InputError(path.string(), "",
                     "expected " + std::to_string(channels) + " channel(s), the file has " +
                         std::to_string(spec.nchannels));
  }
  data.resize(static_cast<size_t>(spec.width) * spec.height * channels);
  ImageSize size{spec.width, spec.height};
  if (!in->read_image(0, 0, 0, channels, type, data.data()))
    throw InputError(path.string(), "", "reading the pixels failed: " + in->geterror());
  in->close();
  return size;
}

}  // namespace

void write_rgb_image(const fs::path& path, int width, int height, const std::vector<uint8_t>& rgb,
                     int jpeg_quality) {
  check_buffer(path, width, height, rgb.size(), 3);
  const std::string ext = lower_extension(path);
  OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::UINT8);
  if (ext == ".jpg" || ext == ".jpeg") {
    if (jpeg_quality < 1 || jpeg_quality > 100)
      throw InputError(path.string(), "jpeg_quality", "must be in [1, 100]");
    spec.attribute("Compression", "jpeg:" + std::to_string(jpeg_quality));
    spec.attribute("CompressionQuality", jpeg_quality);
  } else if (ext != ".png") {
    throw InputError(path.string(), "", "RGB images are .jpg, .jpeg or .png, not '" + ext + "'");
  }
  write_atomic(path, spec, OIIO::TypeDesc::UINT8, rgb.data());
}

void write_depth_exr(const fs::path& path, int width, int height, const std::vector<float>& depth) {
  check_buffer(path, width, height, depth.size(), 1);
  if (lower_extension(path) != ".exr") throw InputError(path.string(), "", "depth images are .exr");
  OIIO::ImageSpec spec(width, height, 1, OIIO::TypeDesc::FLOAT);
  spec.channelnames = {"Y"};  // what single-channel readers (OpenCV, OIIO) expect
  spec.attribute("compression", "zip");
  // OpenImageIO stamps EXR files with the current time unless DateTime is set; a fixed
  // value keeps the bytes a pure function of the pixels.
  spec.attribute("DateTime", "1970:01:01 00:00:00");
  write_atomic(path, spec, OIIO::TypeDesc::FLOAT, depth.data());
}

void write_ids_png(const fs::path& path, int width, int height, const std::vector<uint16_t>& ids) {
  check_buffer(path, width, height, ids.size(), 1);
  if (lower_extension(path) != ".png") throw InputError(path.string(), "", "id images are .png");
  OIIO::ImageSpec spec(width, height, 1, OIIO::TypeDesc::UINT16);
  write_atomic(path, spec, OIIO::TypeDesc::UINT16, ids.data());
}

void write_view_images(const RenderedView& view, const fs::path& rgb_path,
                       const fs::path& depth_path, const fs::path& ids_path, int jpeg_quality) {
  if (!rgb_path.empty()) {
    if (view.rgb.empty())
      throw InputError(rgb_path.string(), "", "the view was rendered without shading (no RGB)");
    write_rgb_image(rgb_path, view.width, view.height, view.rgb, jpeg_quality);
  }
  if (!depth_path.empty()) write_depth_exr(depth_path, view.width, view.height, view.depth);
  if (!ids_path.empty()) write_ids_png(ids_path, view.width, view.height, view.ids);
}

ImageSize read_rgb_image(const fs::path& path, std::vector<uint8_t>& rgb) {
  return read_image(path, 3, OIIO::TypeDesc::UINT8, rgb);
}
ImageSize read_depth_exr(const fs::path& path, std::vector<float>& depth) {
  return read_image(path, 1, OIIO::TypeDesc::FLOAT, depth);
}
ImageSize read_ids_png(const fs::path& path, std::vector<uint16_t>& ids) {
  return read_image(path, 1, OIIO::TypeDesc::UINT16, ids);
}

}  // namespace csrd
