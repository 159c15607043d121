#include "eval/evaluation.h"

#include <algorithm>
#include <set>

#include "core/error.h"

namespace csrd {

Protocol parse_protocol(const std::string& name) {
  if (name == "id") return Protocol::kId;
  if (name == "match") return Protocol::kMatch;
  if (name == "all") return Protocol::kAll;
  throw InputError("command line", "--protocol", "expected id, match or all, got '" + name + "'");
}

std::string protocol_name(Protocol p) {
  switch (p) {
    case Protocol::kId:
      return "id";
    case Protocol::kMatch:
      return "match";
    case Protocol::kAll:
      break;
  }
  return "all";
}

std::vector<int> split_frames(const DatasetManifest& manifest, const Split& split) {
  std::vector<int> out;
  for (const auto& f : manifest.frames)
    if (split.contains(f.split)) out.push_back(f.frame);
  return out;
}

EvalData load_eval_data(const EvalPaths& paths, const Split& split) {
  EvalData d;
  d.manifest = read_dataset_manifest(paths.dataset);
  d.predictions_file = paths.predictions.string();
  d.predictions = read_predictions(paths.predictions);
  d.detections_file = paths.detections.string();
  d.detections = read_detections(paths.detections);
  const auto ids_path = paths.detection_ids.empty() ? default_detection_ids_path(paths.detections)
                                                    : paths.detection_ids;
  d.ids_file = ids_path.string();
  if (!std::filesystem::exists(ids_path))
    throw InputError(d.ids_file, "",
                     "the id sidecar (detections_gt) is missing; pass --detections-gt");
  d.ids = read_detection_ids(ids_path);

  std::set<int> needed;
  for (int f : split_frames(d.manifest, split)) needed.insert(f);
  for (const auto& f : d.predictions.frames)
    if (d.manifest.find_frame(f.frame)) needed.insert(f.frame);
  for (int f : needed) {
    const auto path = frame_annotation_path(paths.dataset, f);
    if (!std::filesystem::exists(path))
      throw InputError(path.string(), "",
                       "annotation of frame " + std::to_string(f) + " is missing");
    d.annotations.emplace(f, read_frame_annotation(path));
  }
  validate_eval_data(d, split);
  return d;
}

void validate_eval_data(const EvalData& d, const Split& split) {
  const std::vector<int> frames = split_frames(d.manifest, split);
  if (frames.empty())
    throw InputError(d.manifest.dataset_id, "--split",
                     "the dataset has no frames in split '" + split.name() + "'");
  std::map<int, std::vector<int>> views_by_frame;
  for (const auto& [f, ann] : d.annotations)
    for (const auto& c : ann.cameras) views_by_frame[f].push_back(c.view);

  for (int f : frames) {
    auto ann = d.annotations.find(f);
    CSRD_CHECK(ann != d.annotations.end(), "annotation of a split frame not loaded");
    const FrameDetections* fd = d.detections.find_frame(f);
    if (!fd)
      throw InputError(d.detections_file, "frame " + std::to_string(f),
                       "no detections for this frame of split '" + split.name() + "'");
    for (const auto& v : fd->views)
      if (!ann->second.find_camera(v.view))
        throw InputError(
            d.detections_file, "frame " + std::to_string(f),
            "detections for view " + std::to_string(v.view) + ", which the frame does not have");
  }
  check_detection_ids_cover(d.detections, d.ids, d.ids_file);
  for (const auto& [f, fi] : d.ids.frames) {
    auto ann = d.annotations.find(f);
    if (ann == d.annotations.end()) continue;  // a frame not scored
    for (const auto& [view, ids] : fi.ids_by_view)
      for (size_t i = 0; i < ids.size(); ++i)
        if (ids[i] > 0 && !ann->second.find_subject(ids[i]))
          throw InputError(d.ids_file,
                           "frame " + std::to_string(f) + " view " + std::to_string(view) +
                               " ids/" + std::to_string(i),
                           "subject id " + std::to_string(ids[i]) + " is not in the frame");
  }
  validate_predictions(d.predictions, d.manifest, views_by_frame, d.detections, d.predictions_file);
}

EgoTruth frame_truth(const FrameAnnotation& ann, const FramePrediction* prediction) {
  int ref = 1;
  if (prediction) {
    ref = prediction->reference_view;
  } else if (!ann.find_camera(1) && !ann.cameras.empty()) {
    ref = ann.cameras.front().view;
    for (const auto& c : ann.cameras) ref = std::min(ref, c.view);
  }
  return ego_truth(ann, ref);
}

void summarize_frames(const std::vector<FrameResult>& frames, EvalResult& r) {
  std::vector<CameraError> cams;
  std::vector<IdProtocolFrame> ids;
  std::vector<MatchProtocolFrame> matches;
  std::vector<AssociationFrame> assoc;
  std::vector<std::optional<double>> geo;
  r.frames_expected = static_cast<int>(frames.size());
  r.frames_predicted = 0;
  for (const auto& f : frames) {
    r.frames_predicted += f.predicted;
    cams.insert(cams.end(), f.cameras.begin(), f.cameras.end());
    ids.push_back(f.id);
    matches.push_back(f.match);
    assoc.push_back(f.association);
    geo.push_back(f.geometric_similarity);
  }
  r.cameras = summarize_cameras(cams);
  r.subjects_id = summarize_id(ids);
  r.subjects_match = summarize_match(matches);
  r.association = summarize_association(assoc);
  r.geometric_similarity = summarize_geometric_similarity(geo);
}

EvalResult evaluate(const EvalData& d, const EvalOptions& options) {
  EvalResult r;
  r.dataset_id = d.manifest.dataset_id;
  r.method = d.predictions.method;
  r.split = options.split.name();
  r.protocol = options.protocol;
  r.match_gate_m = options.match_gate_m;
  std::map<int, const FramePrediction*> pred;
  for (const auto& f : d.predictions.frames) pred[f.frame] = &f;
  const std::vector<int> frames = split_frames(d.manifest, options.split);
  const std::set<int> in_split(frames.begin(), frames.end());
  for (const auto& [f, p] : pred) r.frames_outside_split += !in_split.count(f);

  static const FrameDetectionIds kNoIds;
  for (int f : frames) {
    const FrameAnnotation& ann = d.annotations.at(f);
    auto it = pred.find(f);
    const FramePrediction* p = it == pred.end() ? nullptr : it->second;
    const FrameDetectionIds* ids = d.ids.find_frame(f);
    FrameResult fr;
    fr.frame = f;
    fr.predicted = p != nullptr;
    const EgoTruth truth = frame_truth(ann, p);
    fr.reference_view = truth.reference_view;
    fr.cameras = camera_errors(truth, p);
    fr.id = score_subjects_id(truth, p, ids);
    fr.match = score_subjects_match(truth, p, options.match_gate_m);
    fr.association = score_association(f, p, ids ? *ids : kNoIds);
    fr.geometric_similarity = frame_geometric_similarity(fr.id);
    r.frames.push_back(std::move(fr));
  }
  summarize_frames(r.frames, r);
  return r;
}

}  // namespace csrd
