#include "benchmarks/speed_data.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <optional>

#include "core/dataset_files.h"
#include "core/error.h"
#include "core/rng.h"
#include "generator/dataset_writer.h"
#include "generator/scene_config.h"

namespace csrd::speed {
namespace fs = std::filesystem;

fs::path default_cache_dir() {
  if (const char* env = std::getenv("CSRD_SPEED_CACHE"); env && *env) return env;
  return fs::temp_directory_path() / "csrd-speed-cache";
}

size_t SpeedData::images_per_frame() const { return static_cast<size_t>(config.views) + 1; }

namespace {

// Generates the dataset into <cache>/<dataset id> unless a complete copy is there:
// written to a private folder first, then renamed, so a crashed run leaves no
// half-written dataset that a later run would take for complete.
fs::path cached_dataset(const SpeedOptions& options) {
  ConfigRequest request;
  request.preset = options.preset;
  request.frames = options.frames;
  request.set = options.set;
  const SceneConfig config = resolve_config(request);
  const std::string id = dataset_id(config, true);
  const fs::path dir = (options.cache_dir.empty() ? default_cache_dir() : options.cache_dir) / id;
  if (fs::exists(dir / "dataset.json")) return dir;
  const fs::path tmp = dir.string() + ".tmp" + std::to_string(::getpid());
  fs::remove_all(tmp);
  GenerateOptions generate;
  generate.out = tmp;
  generate.images = true;
  std::fprintf(stderr, "csrd_speed: generating %s (%d frames) into %s\n", id.c_str(),
               options.frames, dir.string().c_str());
  generate_dataset(config, generate);
  std::error_code ec;
  fs::rename(tmp, dir, ec);  // another run may have won the race: use its copy
  fs::remove_all(tmp);
  return dir;
}

// LocoNet and tuned parameters of the dataset's preset, or csrd2's when the preset
// ships none (speed does not depend on which weights are loaded).
std::string model_preset_for(const std::string& preset) {
  return fs::exists(default_loconet_path(preset)) && fs::exists(default_tuned_params_path(preset))
             ? preset
             : "csrd2";
}

SpeedData make_speed_data(const SpeedOptions& options) {
  SpeedData d;
  d.root = options.dataset.empty() ? cached_dataset(options) : options.dataset;
  d.manifest = read_dataset_manifest(d.root);
  if (!d.manifest.has_images)
    throw InputError((d.root / "dataset.json").string(), "has_images",
                     "the speed benchmarks need a dataset with images");
  d.config = config_from_json(d.manifest.config, (d.root / "dataset.json").string());
  d.annotations = read_dataset_frames(d.root, d.manifest, Split::all());
  if (d.annotations.empty())
    throw InputError((d.root / "dataset.json").string(), "frames", "at least one frame");

  // Detections: the pifpaf model, seeded like `csrd detect` (fixed here so that pipeline
  // timings stay comparable whatever `csrd detect` defaults to).
  d.detector = detector_params_for_model("pifpaf", "csrd_speed");
  for (const FrameAnnotation& f : d.annotations) {
    FrameDetectionResult r = simulate_frame_detections(f, d.detector, d.manifest.seed);
    d.detection_ids.frames.emplace(f.frame, std::move(r.ids));
    d.detections.frames.emplace(f.frame, std::move(r.detections));
  }

  // Pipeline: bevsee's inputs, features, observations and registration per frame.
  d.model_preset = model_preset_for(d.manifest.preset);
  d.loconet = LocoNet::load(default_loconet_path(d.model_preset));
  d.tuned = read_tuned_params(default_tuned_params_path(d.model_preset));
  d.bevsee = method_spec("bevsee", d.tuned);
  d.inputs = frame_inputs(d.root, d.manifest, d.detections, Split::all(), true);
  for (const FrameInputs& in : d.inputs) {
    std::vector<BgrImage> images;
    for (const fs::path& p : in.images) images.push_back(read_bgr_image(p));
    d.images.push_back(std::move(images));
    d.features.push_back(extract_features(in, d.loconet, d.tuned.reid_network.get()));
    d.observations.push_back(
        make_observation(in.frame, d.features.back(), d.bevsee, d.tuned, nullptr));
    d.selfsup_frames.push_back(
        {d.features.back(), register_frame(d.observations.back(), d.bevsee.params)});
  }
  d.predictions =
      run_method(d.bevsee, d.inputs, d.loconet, d.manifest.dataset_id, d.tuned, nullptr);

  // The generator's scenes of the same frames (kAllInView: the listing renders use).
  d.builder = std::make_unique<FrameBuilder>(d.config);
  for (const FrameAnnotation& f : d.annotations)
    d.built.push_back(d.builder->build(f.frame, ListingRule::kAllInView));
  return d;
}

std::optional<SpeedOptions> g_options;

}  // namespace

const SpeedData& speed_data(const SpeedOptions& options) {
  if (!g_options) g_options = options;
  static const SpeedData data = make_speed_data(*g_options);
  return data;
}

const SpeedData& speed_data() {
  CSRD_CHECK(g_options.has_value(), "speed_data(options) must be called first");
  return speed_data(*g_options);
}

}  // namespace csrd::speed
