#include "generator/dataset_writer.h"

#include <tbb/parallel_for.h>

#include <chrono>
#include <mutex>

#include "core/rng.h"

#include "core/error.h"
#include "core/sha256.h"
#include "generator/frame_builder.h"
#include "generator/image_io.h"
#include "generator/renderer.h"
#include "generator/visible_boxes.h"

namespace csrd {

std::map<std::string, std::string> human_asset_checksums(const SceneConfig& config) {
  std::map<std::string, std::string> sums;
  for (const auto& name : config.humans) {
    const std::filesystem::path gltf = resolve_data_path(name);
    if (!std::filesystem::exists(gltf))
      throw InputError(gltf.string(), "", "human asset not found");
    sums[name] = sha256_file_hex(gltf);
    if (gltf.extension() != ".gltf") continue;
    // External buffers are part of the asset too.
    const Json doc = read_json_file(gltf);
    if (!doc.contains("buffers") || !doc["buffers"].is_array()) continue;
    for (const auto& b : doc["buffers"]) {
      if (!b.contains("uri") || !b["uri"].is_string()) continue;
      const std::string uri = b["uri"].get<std::string>();
      if (uri.rfind("data:", 0) == 0) continue;
      const auto bin = gltf.parent_path() / uri;
      if (std::filesystem::exists(bin)) sums[name + "#" + uri] = sha256_file_hex(bin);
    }
  }
  return sums;
}

std::string dataset_id(const SceneConfig& config, bool images) {
  std::string assets;
  for (const auto& [name, sha] : human_asset_checksums(config)) assets += name + "=" + sha + ";";
  const std::string key = dump_json(config.resolved) + "|" + std::to_string(config.seed) + "|" +
                          CSRD_VERSION + "|" + (images ? "images" : "annotations") + "|" + assets;
  return config.name + "-" + sha256_hex(key).substr(0, 12);
}

std::pair<int, int> parse_frame_range(const std::string& text) {
  const auto colon = text.find(':');
  try {
    if (colon == std::string::npos) throw std::invalid_argument("no colon");
    size_t used_a = 0, used_b = 0;
    const int a = std::stoi(text.substr(0, colon), &used_a);
    const int b = std::stoi(text.substr(colon + 1), &used_b);
    if (used_a != colon || used_b != text.size() - colon - 1 || a < 0 || b <= a)
      throw std::invalid_argument("bad numbers");
    return {a, b};
  } catch (const std::exception&) {
    throw InputError("--frame-range", "",
                     "expected a:b with 0 <= a < b (frames a..b-1), got '" + text + "'");
  }
}

namespace {

struct FrameResult {
  ManifestFrame manifest;
  int people = 0;
  int view_annotations = 0;
  int images = 0;
};

// views: folders to make for images (0 = no images).
void prepare_output(const std::filesystem::path& out, const std::string& id, bool overwrite,
                    int views, DatasetManifest& existing, bool& has_existing) {
  namespace fs = std::filesystem;
  has_existing = false;
  if (fs::exists(out / "dataset.json")) {
    DatasetManifest m = read_dataset_manifest(out);
    if (m.dataset_id == id) {
      existing = std::move(m);
      has_existing = true;
    } else if (!overwrite) {
      throw InputError((out / "dataset.json").string(), "dataset_id",
                       "the folder holds another dataset (" + m.dataset_id +
                           ", this config makes " + id +
                           "); pass --overwrite to replace it or choose another --out");
    }
  } else if (fs::exists(out) && !fs::is_empty(out) && !overwrite) {
    throw InputError(
        out.string(), "",
        "output folder exists and is not a csrd dataset; pass --overwrite or choose another --out");
  }
  if (overwrite && !has_existing) {
    for (const char* sub : {"frames", "images", "depth", "ids"}) fs::remove_all(out / sub);
    fs::remove(out / "dataset.json");
  }
  fs::create_directories(out / "frames");
  if (views > 0) {
    for (const char* kind : {"images", "depth", "ids"}) {
      fs::create_directories(out / kind / "top");
      for (int k = 1; k <= views; ++k)
        fs::create_directories(out / kind / ("view" + std::to_string(k)));
    }
  }
}

}  // namespace

GenerateSummary generate_dataset(const SceneConfig& config, const GenerateOptions& options,
                                 const std::function<void(int, int)>& progress) {
  const auto start = std::chrono::steady_clock::now();
  const std::string id = dataset_id(config, options.images);
  int first = 0, last = config.total_frames();
  if (options.frame_range) {
    std::tie(first, last) = *options.frame_range;
    if (last > config.total_frames())
      throw InputError("--frame-range", "",
                       "frames end at " + std::to_string(config.total_frames()) +
                           " for this config, asked for up to " + std::to_string(last));
  }
  DatasetManifest existing;
  bool has_existing = false;
  prepare_output(options.out, id, options.overwrite, options.images ? config.views : 0, existing,
                 has_existing);

  const FrameBuilder builder(config);
  const int count = last - first;
  std::vector<FrameResult> results(count);
  std::mutex progress_mutex;
  int done = 0;
  tbb::parallel_for(0, count, [&](int i) {
    const int frame = first + i;
    BuiltFrame built = builder.build(
        frame, options.images ? ListingRule::kAllInView : ListingRule::kSampledSurface);
    FrameResult& r = results[i];
    r.manifest.frame = frame;
    r.manifest.split = built.annotation.split;
    r.people = static_cast<int>(built.annotation.subjects.size());
    if (options.images) {
      RenderSettings settings;
      settings.samples_per_pixel = config.samples_per_pixel;
      const std::string stem = frame_stem(frame);
      const std::string ext = "." + config.image_format;
      auto render_one = [&](const PinholeCamera& camera, const std::string& folder,
                            ViewAnnotation* view) {
        const uint64_t pixel_seed =
            hash_keys({config.seed, kRenderStream, static_cast<uint64_t>(frame),
                       static_cast<uint64_t>(view ? view->view : 0)});
        const RenderedView rendered =
            render_view(*built.scene, camera, built.annotation.environment, settings, pixel_seed);
        if (view) apply_id_buffer(*view, *built.scene, camera, rendered);
        const std::string rgb = "images/" + folder + "/" + stem + ext;
        const std::string depth = "depth/" + folder + "/" + stem + ".exr";
        const std::string ids = "ids/" + folder + "/" + stem + ".png";
        write_view_images(rendered, options.out / rgb, options.out / depth, options.out / ids,
                          config.jpeg_quality);
        for (const auto& rel : {rgb, depth, ids})
          r.manifest.files_sha256[rel] = sha256_file_hex(options.out / rel);
        r.images += 1;
      };
      for (size_t k = 0; k < built.annotation.cameras.size(); ++k)
        render_one(built.annotation.cameras[k].camera,
                   "view" + std::to_string(built.annotation.cameras[k].view),
                   &built.annotation.views[k]);
      render_one(built.annotation.top.camera, "top", nullptr);
    }
    r.view_annotations = 0;
    for (const auto& v : built.annotation.views)
      r.view_annotations += static_cast<int>(v.annotations.size());
    const std::string bytes = dump_json(to_json(built.annotation));
    const std::string rel = "frames/" + frame_stem(frame) + ".json";
    write_file_atomic(options.out / rel, bytes);
    r.manifest.files_sha256[rel] = sha256_hex(bytes);
    if (progress) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      progress(++done, count);
    }
  });

  DatasetManifest manifest = has_existing ? existing : DatasetManifest{};
  manifest.dataset_id = id;
  manifest.generator_version = CSRD_VERSION;
  manifest.seed = config.seed;
  manifest.preset = config.name;
  manifest.num_views = config.views;
  manifest.has_images = options.images;
  manifest.config = config.resolved;
  std::map<int, ManifestFrame> frames;
  for (auto& f : manifest.frames) frames[f.frame] = std::move(f);
  GenerateSummary summary;
  summary.dataset_id = id;
  for (auto& r : results) {
    summary.frames++;
    summary.people += r.people;
    summary.view_annotations += r.view_annotations;
    summary.images += r.images;
    frames[r.manifest.frame] = std::move(r.manifest);
  }
  manifest.frames.clear();
  for (auto& [f, mf] : frames) manifest.frames.push_back(std::move(mf));
  write_json_atomic(options.out / "dataset.json", to_json(manifest));
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace csrd
