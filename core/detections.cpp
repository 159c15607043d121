#include "core/detections.h"

#include <algorithm>
#include <sstream>

#include "core/error.h"
#include "core/geometry.h"

namespace csrd {

namespace {
constexpr double kPixels = 1e-4;
constexpr double kUnit = 1e-6;

// Calls `per_object(json, source)` for every frame object of a .jsonl file or a folder.
template <typename F>
void for_each_frame_object(const std::filesystem::path& path, F per_object) {
  namespace fs = std::filesystem;
  if (fs::is_directory(path)) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(path)) {
      if (e.path().extension() != ".json") continue;
      // A folder or device named like a frame file is a broken folder, not one to skip.
      if (!e.is_regular_file())
        throw InputError(e.path().string(), "",
                         "not a regular file: a detections folder holds one <frame>.json file "
                         "per frame");
      files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());  // deterministic order of errors
    for (const auto& f : files) per_object(read_json_file(f), f.string());
    return;
  }
  if (!fs::exists(path)) throw InputError(path.string(), "", "file or folder does not exist");
  for_each_json_line(path, [&](const std::string& line, int line_no) {
    const std::string source = path.string() + " line " + std::to_string(line_no);
    per_object(parse_json_text(line, source), source);
  });
}

void write_jsonl(const std::filesystem::path& path, const std::vector<Json>& objects) {
  std::string bytes;
  for (const auto& o : objects) bytes += o.dump() + "\n";
  write_file_atomic(path, bytes);
}

int view_number(const JsonView& v) {
  const int view = v.as_int();
  if (view < 1) v.fail("views are numbered from 1");
  return view;
}
}  // namespace

const ViewDetections* FrameDetections::find_view(int view) const {
  for (const auto& v : views)
    if (v.view == view) return &v;
  return nullptr;
}

const FrameDetections* DetectionSet::find_frame(int frame) const {
  auto it = frames.find(frame);
  return it == frames.end() ? nullptr : &it->second;
}

Json to_json(const FrameDetections& f) {
  Json views = Json::array();
  for (const auto& v : f.views) {
    Json dets = Json::array();
    for (const auto& d : v.detections) {
      Json box = Json::array();
      for (int i = 0; i < 4; ++i) box.push_back(round_to(d.bbox[i], kPixels));
      box.push_back(round_to(d.bbox[4], kUnit));
      Json kps = Json::array();
      for (const auto& k : d.keypoints)
        kps.push_back(
            Json::array({round_to(k.u, kPixels), round_to(k.v, kPixels), round_to(k.conf, kUnit)}));
      dets.push_back({{"bbox", box}, {"keypoints", kps}});
    }
    views.push_back({{"view", v.view}, {"detections", dets}});
  }
  return {{"frame", f.frame}, {"views", views}};
}

FrameDetections frame_detections_from_json(const Json& json, const std::string& file) {
  const JsonView root(json, file);
  root.expect_object();
  FrameDetections f;
  f.frame = root.at("frame").as_int();
  if (f.frame < 0) root.at("frame").fail("frame numbers are non-negative");
  const JsonView views = root.at("views");
  for (size_t i = 0; i < views.size(); ++i) {
    const JsonView vj = views.at(i);
    ViewDetections v;
    v.view = view_number(vj.at("view"));
    if (f.find_view(v.view)) vj.at("view").fail("view " + std::to_string(v.view) + " listed twice");
    const JsonView dets = vj.at("detections");
    if (dets.size() > kMaxDetectionsPerView)
      dets.fail(std::to_string(dets.size()) + " detections in one view; at most " +
                std::to_string(kMaxDetectionsPerView));
    for (size_t k = 0; k < dets.size(); ++k) {
      const JsonView dj = dets.at(k);
      Detection d;
      const JsonView box = dj.at("bbox");
      box.expect_array(5);
      for (size_t c = 0; c < 5; ++c) d.bbox[c] = box.at(c).as_number();
      if (d.bbox[2] < d.bbox[0] || d.bbox[3] < d.bbox[1])
        box.fail("box must satisfy x1 <= x2 and y1 <= y2");
      if (d.bbox[4] < 0.0 || d.bbox[4] > 1.0) box.at(4).fail("score must be in [0, 1]");
      const JsonView kps = dj.at("keypoints");
      kps.expect_array(kNumCocoJoints);
      for (int j = 0; j < kNumCocoJoints; ++j) {
        const JsonView kp = kps.at(j);
        kp.expect_array(3);
        d.keypoints[j] = {kp.at(0).as_number(), kp.at(1).as_number(), kp.at(2).as_number()};
        if (d.keypoints[j].conf < 0.0 || d.keypoints[j].conf > 1.0)
          kp.at(2).fail("keypoint confidence must be in [0, 1]");
      }
      v.detections.push_back(d);
    }
    f.views.push_back(std::move(v));
  }
  return f;
}

DetectionSet read_detections(const std::filesystem::path& path) {
  DetectionSet set;
  for_each_frame_object(path, [&](const Json& j, const std::string& source) {
    FrameDetections f = frame_detections_from_json(j, source);
    if (set.frames.count(f.frame))
      throw InputError(source, "/frame", "frame " + std::to_string(f.frame) + " listed twice");
    set.frames.emplace(f.frame, std::move(f));
  });
  return set;
}

void write_detections_jsonl(const std::filesystem::path& path, const DetectionSet& set) {
  std::vector<Json> objects;
  for (const auto& [frame, f] : set.frames) objects.push_back(to_json(f));
  write_jsonl(path, objects);
}

int FrameDetectionIds::id_of(int view, int index) const {
  auto it = ids_by_view.find(view);
  if (it == ids_by_view.end() || index < 0 || index >= static_cast<int>(it->second.size()))
    return 0;
  return it->second[index];
}

const FrameDetectionIds* DetectionIdSet::find_frame(int frame) const {
  auto it = frames.find(frame);
  return it == frames.end() ? nullptr : &it->second;
}

Json to_json(const FrameDetectionIds& f) {
  Json views = Json::array();
  for (const auto& [view, ids] : f.ids_by_view) {
    Json a = Json::array();
    for (int id : ids) a.push_back(id > 0 ? Json(id) : Json(nullptr));
    views.push_back({{"view", view}, {"ids", a}});
  }
  return {{"frame", f.frame}, {"views", views}};
}

FrameDetectionIds frame_detection_ids_from_json(const Json& json, const std::string& file) {
  const JsonView root(json, file);
  root.expect_object();
  FrameDetectionIds f;
  f.frame = root.at("frame").as_int();
  if (f.frame < 0) root.at("frame").fail("frame numbers are non-negative");
  const JsonView views = root.at("views");
  for (size_t i = 0; i < views.size(); ++i) {
    const JsonView vj = views.at(i);
    const int view = view_number(vj.at("view"));
    if (f.ids_by_view.count(view))
      vj.at("view").fail("view " + std::to_string(view) + " listed twice");
    const JsonView ids = vj.at("ids");
    std::vector<int>& out = f.ids_by_view[view];
    for (size_t k = 0; k < ids.size(); ++k) {
      const JsonView id = ids.at(k);
      if (id.json().is_null()) {
        out.push_back(0);
        continue;
      }
      const int value = id.as_int();
      if (value <= 0) id.fail("subject ids are positive integers (null = no subject)");
      out.push_back(value);
    }
  }
  return f;
}

DetectionIdSet read_detection_ids(const std::filesystem::path& path) {
  DetectionIdSet set;
  for_each_frame_object(path, [&](const Json& j, const std::string& source) {
    FrameDetectionIds f = frame_detection_ids_from_json(j, source);
    if (set.frames.count(f.frame))
      throw InputError(source, "/frame", "frame " + std::to_string(f.frame) + " listed twice");
    set.frames.emplace(f.frame, std::move(f));
  });
  return set;
}

void write_detection_ids_jsonl(const std::filesystem::path& path, const DetectionIdSet& set) {
  std::vector<Json> objects;
  for (const auto& [frame, f] : set.frames) objects.push_back(to_json(f));
  write_jsonl(path, objects);
}

std::filesystem::path default_detection_ids_path(const std::filesystem::path& detections) {
  std::filesystem::path p = detections;
  if (p.has_filename() == false) p = p.parent_path();  // "dets/" -> "dets"
  if (std::filesystem::is_directory(p)) return p.parent_path() / (p.filename().string() + "_gt");
  return p.parent_path() / (p.stem().string() + "_gt" + p.extension().string());
}

void check_detection_ids_cover(const DetectionSet& detections, const DetectionIdSet& ids,
                               const std::string& ids_file) {
  for (const auto& [frame, f] : detections.frames) {
    const FrameDetectionIds* fi = ids.find_frame(frame);
    const std::string where = "frame " + std::to_string(frame);
    if (!fi) throw InputError(ids_file, where, "the id sidecar has no entry for this frame");
    for (const auto& v : f.views) {
      auto it = fi->ids_by_view.find(v.view);
      const size_t n = it == fi->ids_by_view.end() ? 0 : it->second.size();
      if (n != v.detections.size())
        throw InputError(ids_file, where + " view " + std::to_string(v.view),
                         "the sidecar lists " + std::to_string(n) +
                             " ids but the detections file " + std::to_string(v.detections.size()) +
                             " detections");
    }
    for (const auto& [view, list] : fi->ids_by_view)
      if (!f.find_view(view) && !list.empty())
        throw InputError(ids_file, where + " view " + std::to_string(view),
                         "the sidecar lists ids for a view without detections");
  }
  for (const auto& [frame, fi] : ids.frames)
    if (!detections.find_frame(frame))
      throw InputError(ids_file, "frame " + std::to_string(frame),
                       "the id sidecar lists a frame the detections file does not have");
}

}  // namespace csrd
