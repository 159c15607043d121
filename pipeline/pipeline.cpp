#include "pipeline/pipeline.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include <tbb/parallel_for.h>

#include "core/dataset_files.h"
#include "core/error.h"
#include "core/geometry.h"
#include "pipeline/methods.h"
#include "pipeline/reid_crops.h"
#include "pipeline/training_data.h"

namespace csrd {

// ---- tuned parameters --------------------------------------------------------------

bool uses_reid_network(AppearanceMode mode) {
  return mode == AppearanceMode::kCnn || mode == AppearanceMode::kCnnSelfSupervised;
}
bool uses_histograms(AppearanceMode mode) {
  return mode == AppearanceMode::kHistogram || mode == AppearanceMode::kSelfSupervised ||
         mode == AppearanceMode::kLearnedMetric;
}

TunedParams read_tuned_params(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) return TunedParams{};
  return tuned_params_from_json(read_json_file(path), path.string());
}

namespace {

VecX read_weights(const JsonView& w, int dims) {
  if (w.size() != static_cast<size_t>(dims))
    w.fail("expected " + std::to_string(dims) + " weights");
  VecX out(dims);
  for (int k = 0; k < dims; ++k) {
    out(k) = w.at(static_cast<size_t>(k)).as_number();
    if (out(k) < 0) w.at(static_cast<size_t>(k)).fail("weights must be >= 0");
  }
  return out;
}

Json weights_json(const VecX& w) {
  Json out = Json::array();
  for (int k = 0; k < w.size(); ++k) out.push_back(round_to(w(k), 1e-6));
  return out;
}

}  // namespace

TunedParams tuned_params_from_json(const Json& j, const std::string& file, bool load_network) {
  TunedParams t;
  const JsonView v(j, file);
  // Gates are read here with their ranges, so a bad file is an error naming it rather than a
  // failed check inside registration (RegistrationParams::check).
  auto in_range = [](const JsonView& x, double lo, double hi) {
    const double value = x.as_number();
    if (value < lo || value > hi) {
      std::ostringstream m;
      m << "value " << value << " is outside [" << lo << ", " << hi << "]";
      x.fail(m.str());
    }
    return value;
  };
  auto similarity = [&](const JsonView& x) { return in_range(x, -1, 1); };
  auto angle = [&](const JsonView& x) { return in_range(x, 0, 180); };
  if (v.at("format").as_string() != "csrd-registration-params 1")
    v.at("format").fail("expected \"csrd-registration-params 1\"");
  t.min_similarity = similarity(v.at("min_similarity"));
  t.max_angle_deg = angle(v.at("max_angle_deg"));
  if (v.has("selfsup_min_similarity")) {
    t.selfsup_min_similarity = similarity(v.at("selfsup_min_similarity"));
    t.selfsup_max_angle_deg = angle(v.at("selfsup_max_angle_deg"));
  }
  if (v.has("consensus_min_similarity"))
    t.consensus_min_similarity = similarity(v.at("consensus_min_similarity"));
  if (v.has("selfsup_weights"))
    t.selfsup_weights = read_weights(v.at("selfsup_weights"), kAppearanceDims);
  if (v.has("reid")) {
    const JsonView r = v.at("reid");
    t.reid_min_similarity = similarity(r.at("min_similarity"));
    t.reid_max_angle_deg = angle(r.at("max_angle_deg"));
    t.reid_rigid_min_similarity = r.has("rigid_min_similarity")
                                      ? similarity(r.at("rigid_min_similarity"))
                                      : t.reid_min_similarity;
    if (r.has("rigid_consensus_min_similarity"))
      t.reid_rigid_consensus_min_similarity = similarity(r.at("rigid_consensus_min_similarity"));
    if (r.has("rigid_match_similarity_weight_m"))
      t.reid_rigid_match_similarity_weight_m =
          in_range(r.at("rigid_match_similarity_weight_m"), 0, 100);
    if (r.has("rigid_multiview_min_similarity"))
      t.reid_rigid_multiview_min_similarity = similarity(r.at("rigid_multiview_min_similarity"));
    t.reid_metric = AppearanceMetric::from_json(r.at("metric"));
  }
  if (v.has("cnn")) {
    const JsonView c = v.at("cnn");
    const std::string network = c.at("network").as_string();
    if (network.empty() || network.find('/') != std::string::npos)
      c.at("network").fail("expected a file name beside the parameters file");
    t.cnn_min_similarity = similarity(c.at("min_similarity"));
    t.cnn_max_angle_deg = angle(c.at("max_angle_deg"));
    if (c.has("selfsup_weights")) {
      const JsonView w = c.at("selfsup_weights");
      t.cnn_selfsup_weights = read_weights(w, static_cast<int>(w.size()));
      if (t.cnn_selfsup_weights.size() == 0) w.fail("expected at least one weight");
      t.cnn_selfsup_min_similarity = similarity(c.at("selfsup_min_similarity"));
      t.cnn_selfsup_max_angle_deg = angle(c.at("selfsup_max_angle_deg"));
    }
    if (load_network) {
      t.reid_network = std::make_shared<const ReidNetwork>(
          ReidNetwork::load(std::filesystem::path(file).parent_path() / network));
      if (t.cnn_selfsup_weights.size() && t.cnn_selfsup_weights.size() != t.reid_network->dims())
        c.at("selfsup_weights")
            .fail("expected " + std::to_string(t.reid_network->dims()) +
                  " weights, the network's embedding size");
    }
  }
  if (v.has("facing")) {
    const JsonView f = v.at("facing");
    const std::string network = f.at("network").as_string();
    if (network.empty() || network.find('/') != std::string::npos)
      f.at("network").fail("expected a file name beside the parameters file");
    if (load_network)
      t.facing_network = std::make_shared<const FacingNetwork>(
          FacingNetwork::load(std::filesystem::path(file).parent_path() / network));
  }
  return t;
}

void write_tuned_params(const std::filesystem::path& path, const TunedParams& t,
                        const Json& provenance) {
  Json j;
  j["format"] = "csrd-registration-params 1";
  j["min_similarity"] = t.min_similarity;
  j["max_angle_deg"] = t.max_angle_deg;
  j["selfsup_min_similarity"] = t.selfsup_min_similarity;
  j["selfsup_max_angle_deg"] = t.selfsup_max_angle_deg;
  j["consensus_min_similarity"] = t.consensus_min_similarity;
  if (t.selfsup_weights.size()) j["selfsup_weights"] = weights_json(t.selfsup_weights);
  if (!t.reid_metric.empty()) {
    Json r;
    r["min_similarity"] = t.reid_min_similarity;
    r["max_angle_deg"] = t.reid_max_angle_deg;
    r["rigid_min_similarity"] = t.reid_rigid_min_similarity;
    r["rigid_consensus_min_similarity"] = t.reid_rigid_consensus_min_similarity;
    r["rigid_match_similarity_weight_m"] = t.reid_rigid_match_similarity_weight_m;
    r["rigid_multiview_min_similarity"] = t.reid_rigid_multiview_min_similarity;
    r["metric"] = t.reid_metric.to_json();
    j["reid"] = r;
  }
  if (t.reid_network) {
    Json c;
    c["network"] = t.reid_network->path().filename().string();
    c["min_similarity"] = t.cnn_min_similarity;
    c["max_angle_deg"] = t.cnn_max_angle_deg;
    if (t.cnn_selfsup_weights.size()) {
      c["selfsup_min_similarity"] = t.cnn_selfsup_min_similarity;
      c["selfsup_max_angle_deg"] = t.cnn_selfsup_max_angle_deg;
      c["selfsup_weights"] = weights_json(t.cnn_selfsup_weights);
    }
    j["cnn"] = c;
  }
  if (t.facing_network) j["facing"] = {{"network", t.facing_network->path().filename().string()}};
  j["provenance"] = provenance;
  write_json_atomic(path, j);
}

std::filesystem::path default_tuned_params_path(const std::string& preset) {
  return default_loconet_path(preset).parent_path() / ("registration_" + preset + ".json");
}

std::string model_preset(const std::string& dataset_preset) {
  if (!dataset_preset.empty() && std::filesystem::exists(default_loconet_path(dataset_preset)))
    return dataset_preset;
  return "csrd2";
}

// ---- per-frame work ----------------------------------------------------------------

std::vector<ViewFeatures> extract_features(const FrameInputs& in, const LocoNet& loconet,
                                           const ReidNetwork* reid, const FacingNetwork* facing,
                                           bool histograms) {
  std::vector<ViewFeatures> out;
  const AssumedPinhole pinhole = AssumedPinhole::for_image(in.width, in.height);
  for (size_t v = 0; v < in.detections->views.size(); ++v) {
    const ViewDetections& vd = in.detections->views[v];
    ViewFeatures f;
    f.view = vd.view;
    f.points = loconet.predict(vd.detections, pinhole);
    if (v < in.images.size() && !in.images[v].empty() && !vd.detections.empty()) {
      const BgrImage image = read_bgr_image(in.images[v]);
      // The detections' pixel coordinates refer to the dataset's image size.
      if (image.width != in.width || image.height != in.height)
        throw InputError(in.images[v].string(), "",
                         "image is " + std::to_string(image.width) + "x" +
                             std::to_string(image.height) + " px but the dataset's views are " +
                             std::to_string(in.width) + "x" + std::to_string(in.height) + " px");
      if (histograms) f.appearance = appearance_features(image, vd.detections);
      if (reid || facing) {
        std::vector<BgrImage> crops;
        for (const Detection& d : vd.detections) crops.push_back(reid_crop(image, d));
        if (reid) f.reid = reid->embed_crops(crops);
        if (facing) f.crop_facing = facing->facing_of_crops(crops);
      }
    }
    out.push_back(std::move(f));
  }
  return out;
}

FrameObservation make_observation(int frame, const std::vector<ViewFeatures>& views,
                                  const MethodSpec& method, const TunedParams& tuned,
                                  const FrameDetectionIds* oracle_ids,
                                  const FrameSubjectTruth* subject_truth) {
  const AppearanceMode mode = method.appearance;
  const ObservationOptions& options = method.params.observation;
  CSRD_CHECK(mode != AppearanceMode::kLearnedMetric || !tuned.reid_metric.empty(),
             "kLearnedMetric needs a metric");
  CSRD_CHECK(
      mode != AppearanceMode::kSelfSupervised || tuned.selfsup_weights.size() == kAppearanceDims,
      "kSelfSupervised needs weights");
  CSRD_CHECK(!uses_reid_network(mode) || tuned.reid_network, "kCnn needs the network");
  CSRD_CHECK(mode != AppearanceMode::kCnnSelfSupervised || tuned.cnn_selfsup_weights.size(),
             "kCnnSelfSupervised needs weights");
  FrameObservation obs;
  obs.frame = frame;
  // The reference view is view 1 when present, else the lowest-numbered view.
  std::vector<const ViewFeatures*> order;
  for (const auto& v : views) order.push_back(&v);
  std::stable_sort(order.begin(), order.end(),
                   [](const ViewFeatures* a, const ViewFeatures* b) { return a->view < b->view; });
  for (const auto* v : order) {
    obs.views.push_back({v->view, v->points});
    if (options.crop_facing && !v->crop_facing.empty())
      for (size_t i = 0; i < v->points.size(); ++i)
        obs.views.back().points[i].yaw_deg =
            fused_yaw_deg(v->points[i], v->crop_facing[i], options.crop_facing_weight);
    if (options.subjects != SubjectSource::kLocoNet) {
      CSRD_CHECK(subject_truth, "a SubjectSource oracle needs the annotated subjects");
      const auto truth = subject_truth->find(v->view);
      if (truth == subject_truth->end()) continue;
      std::vector<BevPoint>& points = obs.views.back().points;
      CSRD_CHECK(truth->second.size() == points.size(), "subject truth per detection");
      for (size_t i = 0; i < points.size(); ++i) {
        if (!truth->second[i]) continue;
        if (options.subjects == SubjectSource::kTruth)
          points[i] = *truth->second[i];
        else
          points[i].yaw_deg = truth->second[i]->yaw_deg;
      }
    }
  }
  // The learned metric compares embeddings, computed once per detection.
  std::vector<std::vector<VecX>> embedded(order.size());
  if (mode == AppearanceMode::kLearnedMetric)
    for (size_t v = 0; v < order.size(); ++v)
      for (const VecX& f : order[v]->appearance) embedded[v].push_back(tuned.reid_metric.embed(f));
  const bool cnn = uses_reid_network(mode);
  for (size_t a = 0; a < order.size(); ++a)
    for (size_t b = a + 1; b < order.size(); ++b) {
      const int na = static_cast<int>(order[a]->points.size());
      const int nb = static_cast<int>(order[b]->points.size());
      MatX s = MatX::Constant(na, nb, 0.5);  // no appearance: every pair equally similar
      const bool have_appearance =
          uses_reid_network(mode) ? !order[a]->reid.empty() && !order[b]->reid.empty()
                                  : !order[a]->appearance.empty() && !order[b]->appearance.empty();
      for (int i = 0; i < na; ++i)
        for (int j = 0; j < nb; ++j) {
          const VecX* fa = !have_appearance ? nullptr
                           : cnn            ? &order[a]->reid[i]
                                            : &order[a]->appearance[i];
          const VecX* fb = !have_appearance ? nullptr
                           : cnn            ? &order[b]->reid[j]
                                            : &order[b]->appearance[j];
          switch (mode) {
            case AppearanceMode::kOracleIds: {
              const int ia = oracle_ids->id_of(order[a]->view, i);
              const int ib = oracle_ids->id_of(order[b]->view, j);
              s(i, j) = (ia != 0 && ia == ib) ? 1.0 : 0.0;
              break;
            }
            case AppearanceMode::kHistogram:
              if (fa) s(i, j) = appearance_similarity(*fa, *fb);
              break;
            case AppearanceMode::kSelfSupervised:
              if (fa) s(i, j) = weighted_appearance_similarity(*fa, *fb, tuned.selfsup_weights);
              break;
            case AppearanceMode::kLearnedMetric:
              if (fa) s(i, j) = tuned.reid_metric.similarity(embedded[a][i], embedded[b][j]);
              break;
            case AppearanceMode::kCnn:
              if (fa) s(i, j) = tuned.reid_network->similarity(*fa, *fb);
              break;
            case AppearanceMode::kCnnSelfSupervised:
              if (fa) s(i, j) = tuned.reid_network->similarity(*fa, *fb, tuned.cnn_selfsup_weights);
              break;
          }
        }
      obs.similarity[{static_cast<int>(a), static_cast<int>(b)}] = std::move(s);
    }
  return obs;
}

FramePrediction to_frame_prediction(int frame, const std::vector<ViewFeatures>& views,
                                    const FrameRegistration& reg) {
  FramePrediction fp;
  fp.frame = frame;
  int ref = views.empty() ? 1 : views.front().view;
  for (const auto& v : views) ref = std::min(ref, v.view);
  fp.reference_view = ref;
  for (const auto& [view, pose] : reg.cameras)
    fp.cameras.push_back({view, round_to(pose.x, 1e-4), round_to(pose.y, 1e-4),
                          round_to(wrap_deg(pose.yaw_deg), 1e-3)});
  for (const auto& s : reg.subjects) {
    PredictedSubject ps;
    ps.x = round_to(s.point.x, 1e-4);
    ps.y = round_to(s.point.y, 1e-4);
    ps.yaw_deg = round_to(wrap_deg(s.point.yaw_deg), 1e-3);
    ps.detections = s.members;
    fp.subjects.push_back(std::move(ps));
  }
  return fp;
}

std::vector<FrameInputs> frame_inputs(const std::filesystem::path& root,
                                      const DatasetManifest& manifest,
                                      const DetectionSet& detections, const Split& split,
                                      bool use_images) {
  // The image size is what the image files have; the manifest records it.
  if (manifest.image_width <= 0)
    throw InputError((root / "dataset.json").string(), "/config/image",
                     "missing: the pipeline needs the image size");
  std::vector<FrameInputs> out;
  for (const ManifestFrame& mf : manifest.frames) {
    if (!split.contains(mf.split)) continue;
    const FrameDetections* fd = detections.find_frame(mf.frame);
    if (!fd) continue;
    FrameInputs in;
    in.frame = mf.frame;
    in.detections = fd;
    in.width = manifest.image_width;
    in.height = manifest.image_height;
    if (use_images && manifest.has_images)
      for (const ViewDetections& vd : fd->views)
        in.images.push_back(
            dataset_image_path(root, manifest, mf.frame, "view" + std::to_string(vd.view))
                .value_or(std::filesystem::path()));
    out.push_back(in);
  }
  return out;
}

bool reads_detection_ids(const MethodSpec& method) {
  return method.appearance == AppearanceMode::kOracleIds;
}
bool reads_camera_truth(const MethodSpec& method) {
  return method.params.pose.estimator == PoseEstimator::kTruth;
}
bool reads_subject_truth(const MethodSpec& method) {
  return method.params.observation.subjects != SubjectSource::kLocoNet;
}

std::map<int, std::map<int, Pose2>> read_camera_truth(const std::filesystem::path& root,
                                                      const DatasetManifest& manifest,
                                                      const Split& split) {
  std::map<int, std::map<int, Pose2>> out;
  for (const FrameAnnotation& fa : read_dataset_frames(root, manifest, split)) {
    for (const CameraAnnotation& c : fa.cameras) out[fa.frame][c.view] = c.ground_pose();
    for (int view = 1; view <= manifest.num_views; ++view)
      if (!out[fa.frame].count(view))
        throw InputError(frame_annotation_path(root, fa.frame).string(), "/cameras",
                         "no camera for view " + std::to_string(view) +
                             " (oracle-cameras reads every view's annotated pose)");
  }
  return out;
}

std::map<int, FrameSubjectTruth> read_subject_truth(const std::filesystem::path& root,
                                                    const DatasetManifest& manifest,
                                                    const Split& split,
                                                    const DetectionSet& detections,
                                                    const DetectionIdSet& ids) {
  std::map<int, FrameSubjectTruth> out;
  for (const FrameAnnotation& fa : read_dataset_frames(root, manifest, split)) {
    const FrameDetections* fd = detections.find_frame(fa.frame);
    if (!fd) continue;
    const FrameDetectionIds* fi = ids.find_frame(fa.frame);
    if (!fi)
      throw InputError("id sidecar", "frame " + std::to_string(fa.frame),
                       "frame missing (oracle-vtm reads the subject of every detection)");
    FrameSubjectTruth& frame = out[fa.frame];
    for (const ViewDetections& vd : fd->views) {
      std::vector<std::optional<BevPoint>>& points = frame[vd.view];
      points.resize(vd.detections.size());
      const CameraAnnotation* cam = fa.find_camera(vd.view);
      if (!cam)
        throw InputError(frame_annotation_path(root, fa.frame).string(), "/cameras",
                         "no camera for view " + std::to_string(vd.view) +
                             " (oracle-vtm reads the subjects in every view's ego frame)");
      const Pose2 ego = cam->ground_pose();
      for (size_t i = 0; i < points.size(); ++i) {
        const int id = fi->id_of(vd.view, static_cast<int>(i));
        const SubjectAnnotation* s = id ? fa.find_subject(id) : nullptr;
        if (!s) continue;
        points[i] = subject_in_ego(ego, *s);
      }
    }
  }
  return out;
}

namespace {

// Each non-reference view's annotated pose in the reference view's ego frame
// (read_camera_truth has checked that every frame of the split has every view's camera).
std::map<int, RelativePose> true_cameras_of(const FrameObservation& obs,
                                            const std::map<int, std::map<int, Pose2>>& truth) {
  std::map<int, RelativePose> out;
  if (obs.views.empty()) return out;
  const std::map<int, Pose2>& cameras = truth.at(obs.frame);
  const Pose2& ego = cameras.at(obs.views.front().view);
  for (size_t v = 1; v < obs.views.size(); ++v) {
    const Pose2 p = pose_in_ego(ego, cameras.at(obs.views[v].view));
    out[obs.views[v].view] = RelativePose{p.position.x(), p.position.y(), p.yaw_deg};
  }
  return out;
}

}  // namespace

Predictions run_method(const MethodSpec& method, const std::vector<FrameInputs>& frames,
                       const LocoNet& loconet, const std::string& dataset_id,
                       const TunedParams& tuned, const OracleTruth* oracle) {
  return run_methods({method}, frames, loconet, dataset_id, tuned, oracle).front();
}

std::vector<Predictions> run_methods(const std::vector<MethodSpec>& methods,
                                     const std::vector<FrameInputs>& frames, const LocoNet& loconet,
                                     const std::string& dataset_id, const TunedParams& tuned,
                                     const OracleTruth* oracle) {
  bool any_ids = false, any_cameras = false, any_subjects = false, any_cnn = false,
       any_facing = false;
  bool any_histograms = false;
  for (const MethodSpec& m : methods) {
    any_histograms |= uses_histograms(m.appearance);
    any_ids |= reads_detection_ids(m);
    any_cameras |= reads_camera_truth(m);
    any_subjects |= reads_subject_truth(m);
    any_cnn |= uses_reid_network(m.appearance);
    any_facing |= m.params.observation.crop_facing;
  }
  CSRD_CHECK(!any_cnn || tuned.reid_network, "a network method without the network");
  CSRD_CHECK(!any_facing || tuned.facing_network, "a crop-facing method without the network");
  const ReidNetwork* reid = any_cnn ? tuned.reid_network.get() : nullptr;
  const FacingNetwork* facing = any_facing ? tuned.facing_network.get() : nullptr;
  CSRD_CHECK((any_ids || any_cameras || any_subjects) == (oracle != nullptr),
             "ground truth is for the oracle methods only");
  CSRD_CHECK(!any_ids || oracle->ids, "oracle-ids needs the id sidecar");
  CSRD_CHECK(!any_cameras || oracle->cameras, "oracle-cameras needs the annotated cameras");
  CSRD_CHECK(!any_subjects || oracle->subjects, "oracle-vtm needs the annotated subjects");
  std::vector<Predictions> out(methods.size());
  for (size_t m = 0; m < methods.size(); ++m) {
    out[m].method = methods[m].name;
    out[m].dataset = dataset_id;
    out[m].frames.resize(frames.size());
  }
  // Each frame writes only its own slots, so the result is the same for any schedule.
  tbb::parallel_for(size_t{0}, frames.size(), [&](size_t f) {
    const FrameInputs& in = frames[f];
    const std::vector<ViewFeatures> views =
        extract_features(in, loconet, reid, facing, any_histograms);
    for (size_t m = 0; m < methods.size(); ++m) {
      const bool read_ids = reads_detection_ids(methods[m]);
      const FrameDetectionIds* ids = read_ids ? oracle->ids->find_frame(in.frame) : nullptr;
      if (read_ids && !ids)
        throw InputError("id sidecar", "frame " + std::to_string(in.frame), "frame missing");
      const FrameSubjectTruth* subjects = nullptr;
      if (reads_subject_truth(methods[m])) {
        const auto it = oracle->subjects->find(in.frame);
        CSRD_CHECK(it != oracle->subjects->end(), "subject truth for every frame");
        subjects = &it->second;
      }
      FrameObservation obs = make_observation(in.frame, views, methods[m], tuned, ids, subjects);
      if (reads_camera_truth(methods[m])) obs.true_cameras = true_cameras_of(obs, *oracle->cameras);
      out[m].frames[f] =
          to_frame_prediction(in.frame, views, register_frame(obs, methods[m].params));
    }
  });
  return out;
}

std::vector<Predictions> register_dataset(const RegisterRequest& r) {
  const DatasetManifest manifest = read_dataset_manifest(r.dataset);
  const std::string preset = model_preset(manifest.preset);
  const TunedParams tuned =
      read_tuned_params(r.params.empty() ? default_tuned_params_path(preset) : r.params);
  std::vector<MethodSpec> methods;
  bool need_ids = false, need_cameras = false, need_subjects = false;
  for (const std::string& name : r.methods) {
    methods.push_back(method_spec(name, tuned));
    need_ids |= reads_detection_ids(methods.back());
    need_cameras |= reads_camera_truth(methods.back());
    need_subjects |= reads_subject_truth(methods.back());
  }
  const LocoNet loconet =
      LocoNet::load(r.loconet.empty() ? default_loconet_path(preset) : r.loconet);
  const DetectionSet detections = read_detections(r.detections);
  // Detections must be for this dataset: known frames, existing views.
  for (const auto& [frame, fd] : detections.frames) {
    const std::string where = "frame " + std::to_string(frame);
    if (!manifest.find_frame(frame))
      throw InputError(r.detections.string(), where, "the dataset has no such frame");
    for (const ViewDetections& vd : fd.views)
      if (vd.view > manifest.num_views)
        throw InputError(r.detections.string(), where,
                         "detections for view " + std::to_string(vd.view) +
                             ", but the dataset has " + std::to_string(manifest.num_views) +
                             " views");
  }
  const auto frames = frame_inputs(r.dataset, manifest, detections, r.split, r.use_images);
  // Only the oracles read ground truth; every other method gets a null pointer.
  std::unique_ptr<OracleTruth> oracle;
  if (need_ids || need_cameras || need_subjects) oracle = std::make_unique<OracleTruth>();
  if (need_ids || need_subjects)
    oracle->ids = read_detection_ids(
        r.detections_gt.empty() ? default_detection_ids_path(r.detections) : r.detections_gt);
  if (need_cameras) oracle->cameras = read_camera_truth(r.dataset, manifest, r.split);
  if (need_subjects)
    oracle->subjects = read_subject_truth(r.dataset, manifest, r.split, detections, *oracle->ids);
  return run_methods(methods, frames, loconet, manifest.dataset_id, tuned, oracle.get());
}

}  // namespace csrd
