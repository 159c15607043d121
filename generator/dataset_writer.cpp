#include "generator/dataset_writer.h"

#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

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

bool check_dataset_id(const std::filesystem::path& root, VerifyReport& report) {
  DatasetManifest m;
  try {
    m = read_dataset_manifest(root);
  } catch (const InputError&) {
    return false;  // verify_dataset already reports an unreadable manifest
  }
  if (m.generator_version != CSRD_VERSION) return false;
  try {
    const std::string file = (root / "dataset.json").string();
    SceneConfig config = config_from_json(m.config, file + " /config");
    const std::string id = dataset_id(config, m.has_images);
    if (id != m.dataset_id)
      report.problems.push_back({"dataset.json", "dataset id",
                                 "the manifest's config, seed and image mode give " + id +
                                     ", not " + m.dataset_id +
                                     ": dataset.json was edited after generation"});
  } catch (const InputError& e) {
    report.problems.push_back({"dataset.json", "dataset id",
                               std::string("the manifest's config is not valid: ") + e.what()});
  }
  return true;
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
  int people = 0;
  int view_annotations = 0;
  int images = 0;
};

DatasetManifest manifest_header(const SceneConfig& config, const std::string& id, bool images) {
  DatasetManifest m;
  m.dataset_id = id;
  m.generator_version = CSRD_VERSION;
  m.seed = config.seed;
  m.preset = config.name;
  m.num_views = config.views;
  m.has_images = images;
  m.total_frames = config.total_frames();
  m.config = config.resolved;
  return m;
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
  if (options.shard) {
    if (options.frame_range)
      throw InputError("--shard", "", "give either --shard or --frame-range, not both");
    std::tie(first, last) =
        shard_frame_range(options.shard->first, options.shard->second, config.total_frames());
  }
  DatasetProgress state(options.out, manifest_header(config, id, options.images),
                        options.overwrite);
  namespace fs = std::filesystem;
  fs::create_directories(options.out / "frames");
  if (options.images) {
    for (const char* kind : {"images", "depth", "ids"}) {
      fs::create_directories(options.out / kind / "top");
      for (int k = 1; k <= config.views; ++k)
        fs::create_directories(options.out / kind / ("view" + std::to_string(k)));
    }
  }
  std::vector<int> todo;
  for (int frame = first; frame < last; ++frame)
    if (!options.resume || !state.done(frame)) todo.push_back(frame);

  const FrameBuilder builder(config);
  const int count = static_cast<int>(todo.size());
  std::vector<FrameResult> results(count);
  std::mutex progress_mutex;
  int done = 0;
  // When one frame fails, TBB cancels the others' nested loops (the renderer's tiles)
  // too, so what they just computed may be partial: it must not be written. Cancellation
  // is sticky, so a check after computing and before each write is enough.
  const auto abandoned = [] { return tbb::is_current_task_group_canceling(); };
  tbb::parallel_for(0, count, [&](int i) {
    const int frame = todo[i];
    ManifestFrame mf;
    BuiltFrame built = builder.build(
        frame, options.images ? ListingRule::kAllInView : ListingRule::kSampledSurface);
    FrameResult& r = results[i];
    mf.frame = frame;
    mf.split = built.annotation.split;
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
        if (abandoned()) return;
        if (view) apply_id_buffer(*view, *built.scene, camera, rendered);
        const std::string rgb = "images/" + folder + "/" + stem + ext;
        const std::string depth = "depth/" + folder + "/" + stem + ".exr";
        const std::string ids = "ids/" + folder + "/" + stem + ".png";
        write_view_images(rendered, options.out / rgb, options.out / depth, options.out / ids,
                          config.jpeg_quality);
        for (const auto& rel : {rgb, depth, ids})
          mf.files_sha256[rel] = sha256_file_hex(options.out / rel);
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
    if (abandoned()) return;
    const std::string bytes = dump_json(to_json(built.annotation));
    const std::string rel = "frames/" + frame_stem(frame) + ".json";
    write_file_atomic(options.out / rel, bytes);
    mf.files_sha256[rel] = sha256_hex(bytes);
    state.record(mf);
    if (progress) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      progress(++done, count);
    }
  });

  const DatasetManifest manifest = state.finish();
  GenerateSummary summary;
  summary.dataset_id = id;
  summary.frames = count;
  summary.frames_skipped = (last - first) - count;
  summary.frames_done = static_cast<int>(manifest.frames.size());
  summary.total_frames = manifest.total_frames;
  summary.complete = manifest.complete();
  summary.removed_temp_files = state.removed_temp_files();
  for (const auto& r : results) {
    summary.people += r.people;
    summary.view_annotations += r.view_annotations;
    summary.images += r.images;
  }
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace csrd
