#include "core/predictions.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <map>
#include <regex>

#include "core/dataset_manifest.h"
#include "core/detections.h"
#include "core/error.h"
#include "core/geometry.h"

namespace csrd {

namespace {
constexpr double kMeters = 1e-6;
constexpr double kDegrees = 1e-6;

std::string frame_tag(int frame) { return "frame " + std::to_string(frame); }

// The field path of frame i of the file, e.g. "frame 12: /frames/3/cameras/0/view".
std::string field(int frame, const std::string& path) { return frame_tag(frame) + ": " + path; }

double yaw_from(const JsonView& v) {
  const double yaw = v.as_number();
  if (std::abs(yaw) > kMaxAbsYawDeg)
    v.fail("yaw " + std::to_string(yaw) + " is outside [-360, 360] degrees");
  return yaw;
}

// Reads frame i with a view whose file name carries the frame, so that every error of
// the typed reader names the frame too.
FramePrediction frame_from(const Json& json, const std::string& file, size_t i) {
  const std::string path = "/frames/" + std::to_string(i);
  const JsonView probe(json, file, path);
  probe.expect_object();
  const int frame = probe.at("frame").as_int();
  const JsonView f(json, file + " (" + frame_tag(frame) + ")", path);
  FramePrediction out;
  out.frame = frame;
  out.reference_view = f.at("reference_view").as_int();
  const JsonView cams = f.at("cameras");
  for (size_t c = 0; c < cams.size(); ++c) {
    const JsonView cj = cams.at(c);
    PredictedCamera cam;
    cam.view = cj.at("view").as_int();
    cam.x = cj.at("x").as_number();
    cam.y = cj.at("y").as_number();
    cam.yaw_deg = yaw_from(cj.at("yaw_deg"));
    if (out.find_camera(cam.view)) cj.at("view").fail("camera view listed twice");
    out.cameras.push_back(cam);
  }
  const JsonView subs = f.at("subjects");
  for (size_t s = 0; s < subs.size(); ++s) {
    const JsonView sj = subs.at(s);
    PredictedSubject sub;
    sub.x = sj.at("x").as_number();
    sub.y = sj.at("y").as_number();
    sub.yaw_deg = yaw_from(sj.at("yaw_deg"));
    const JsonView dets = sj.at("detections");
    for (size_t d = 0; d < dets.size(); ++d) {
      const JsonView dj = dets.at(d);
      dj.expect_array(2);
      sub.detections.push_back({dj.at(0).as_int(), dj.at(1).as_int()});
    }
    out.subjects.push_back(std::move(sub));
  }
  return out;
}

// Where in `text` a NaN / Infinity literal stands, for a readable error.
void fail_on_non_finite_literal(const std::string& text, const std::string& file) {
  // Also numbers beyond the double range (1e999), which the parser refuses.
  static const std::regex literal(
      R"([:\[,]\s*(-?(NaN|Infinity|inf|nan)\b|-?\d+(\.\d*)?[eE][+]?\d{3,}))");
  std::smatch m;
  bool found = false;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), literal);
       it != std::sregex_iterator(); ++it) {
    const std::string token = (*it)[1].str();
    if (std::isalpha(static_cast<unsigned char>(token.back())) ||
        !std::isfinite(std::strtod(token.c_str(), nullptr))) {
      m = *it;
      found = true;
      break;
    }
  }
  if (!found) return;
  const size_t pos = static_cast<size_t>(m.position(1));
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + pos, '\n'));
  std::string where = "line " + std::to_string(line);
  // The nearest "frame": N before the literal names the frame.
  static const std::regex frame_key(R"("frame"\s*:\s*(-?\d+))");
  const std::string before = text.substr(0, pos);
  std::string frame;
  for (auto it = std::sregex_iterator(before.begin(), before.end(), frame_key);
       it != std::sregex_iterator(); ++it)
    frame = (*it)[1].str();
  if (!frame.empty()) where = "frame " + frame + ", " + where;
  throw InputError(file, where,
                   "'" + m[1].str() +
                       "' is not a number: values must be finite (NaN and "
                       "infinity are not allowed)");
}
}  // namespace

const PredictedCamera* FramePrediction::find_camera(int view) const {
  for (const auto& c : cameras)
    if (c.view == view) return &c;
  return nullptr;
}

const FramePrediction* Predictions::find_frame(int frame) const {
  for (const auto& f : frames)
    if (f.frame == frame) return &f;
  return nullptr;
}

Json to_json(const Predictions& p) {
  Json frames = Json::array();
  for (const auto& f : p.frames) {
    Json cams = Json::array();
    for (const auto& c : f.cameras)
      cams.push_back({{"view", c.view},
                      {"x", round_to(c.x, kMeters)},
                      {"y", round_to(c.y, kMeters)},
                      {"yaw_deg", round_to(c.yaw_deg, kDegrees)}});
    Json subs = Json::array();
    for (const auto& s : f.subjects) {
      Json dets = Json::array();
      for (const auto& d : s.detections) dets.push_back(Json::array({d.view, d.index}));
      subs.push_back({{"x", round_to(s.x, kMeters)},
                      {"y", round_to(s.y, kMeters)},
                      {"yaw_deg", round_to(s.yaw_deg, kDegrees)},
                      {"detections", dets}});
    }
    frames.push_back({{"frame", f.frame},
                      {"reference_view", f.reference_view},
                      {"cameras", cams},
                      {"subjects", subs}});
  }
  return {{"method", p.method}, {"dataset", p.dataset}, {"frames", frames}};
}

Predictions predictions_from_json(const Json& json, const std::string& file) {
  const JsonView root(json, file);
  root.expect_object();
  Predictions p;
  p.method = root.at("method").as_string();
  if (p.method.empty()) root.at("method").fail("method name must not be empty");
  p.dataset = root.at("dataset").as_string();
  const JsonView frames = root.at("frames");
  frames.expect_array();
  std::map<int, size_t> seen;
  for (size_t i = 0; i < frames.size(); ++i) {
    FramePrediction f = frame_from(frames.json()[i], file, i);
    auto [it, inserted] = seen.emplace(f.frame, i);
    if (!inserted)
      throw InputError(file, field(f.frame, "/frames/" + std::to_string(i) + "/frame"),
                       "frame listed twice (also at /frames/" + std::to_string(it->second) + ")");
    p.frames.push_back(std::move(f));
  }
  return p;
}

Predictions read_predictions(const std::filesystem::path& path) {
  return parse_predictions_text(read_file_bytes(path, kMaxJsonFileBytes), path.string());
}

Predictions parse_predictions_text(const std::string& text, const std::string& file) {
  Json json;
  try {
    json = parse_json_text(text, file);  // depth, NUL bytes, duplicate keys, syntax
  } catch (const InputError&) {
    fail_on_non_finite_literal(text, file);  // a clearer message for NaN / Infinity
    throw;
  }
  return predictions_from_json(json, file);
}

void write_predictions(const std::filesystem::path& path, const Predictions& p) {
  write_json_atomic(path, to_json(p));
}

void validate_predictions(const Predictions& p, const DatasetManifest& manifest,
                          const std::map<int, std::vector<int>>& views_by_frame,
                          const DetectionSet& detections, const std::string& file) {
  if (p.method.empty()) throw InputError(file, "/method", "method name must not be empty");
  if (p.dataset != manifest.dataset_id)
    throw InputError(file, "/dataset",
                     "submission is for dataset '" + p.dataset + "' but the dataset is '" +
                         manifest.dataset_id + "'");
  std::map<int, size_t> seen_frames;
  for (size_t i = 0; i < p.frames.size(); ++i) {
    const FramePrediction& f = p.frames[i];
    const std::string fp = "/frames/" + std::to_string(i);
    auto fail = [&](const std::string& path, const std::string& msg) {
      throw InputError(file, field(f.frame, fp + path), msg);
    };
    auto check_coordinate = [&](double v, const std::string& path) {
      if (std::abs(v) > kMaxAbsCoordinateM)
        fail(path,
             "position " + std::to_string(v) + " m is farther than 1e5 m from the ego camera");
    };
    if (!seen_frames.emplace(f.frame, i).second) fail("/frame", "frame listed twice");
    if (!manifest.find_frame(f.frame)) fail("/frame", "unknown frame (not in dataset.json)");
    auto vit = views_by_frame.find(f.frame);
    if (vit == views_by_frame.end()) fail("/frame", "unknown frame (no annotation)");
    const std::vector<int>& views = vit->second;
    auto known_view = [&](int v) {
      return std::find(views.begin(), views.end(), v) != views.end();
    };
    if (!known_view(f.reference_view))
      fail("/reference_view", "unknown view " + std::to_string(f.reference_view));

    std::vector<int> cam_views;
    for (size_t c = 0; c < f.cameras.size(); ++c) {
      const PredictedCamera& cam = f.cameras[c];
      const std::string cp = "/cameras/" + std::to_string(c);
      if (!known_view(cam.view)) fail(cp + "/view", "unknown view " + std::to_string(cam.view));
      if (cam.view == f.reference_view)
        fail(cp + "/view", "the reference view is at the origin by definition and is not listed");
      if (std::find(cam_views.begin(), cam_views.end(), cam.view) != cam_views.end())
        fail(cp + "/view", "camera view listed twice");
      cam_views.push_back(cam.view);
      if (!std::isfinite(cam.x)) fail(cp + "/x", "expected a finite number");
      if (!std::isfinite(cam.y)) fail(cp + "/y", "expected a finite number");
      check_coordinate(cam.x, cp + "/x"), check_coordinate(cam.y, cp + "/y");
      if (!std::isfinite(cam.yaw_deg)) fail(cp + "/yaw_deg", "expected a finite number");
      if (std::abs(cam.yaw_deg) > kMaxAbsYawDeg) fail(cp + "/yaw_deg", "yaw outside [-360, 360]");
    }

    const FrameDetections* fd = detections.find_frame(f.frame);
    std::map<DetectionRef, size_t> used;  // detection -> subject index
    for (size_t s = 0; s < f.subjects.size(); ++s) {
      const PredictedSubject& sub = f.subjects[s];
      const std::string sp = "/subjects/" + std::to_string(s);
      if (!std::isfinite(sub.x)) fail(sp + "/x", "expected a finite number");
      if (!std::isfinite(sub.y)) fail(sp + "/y", "expected a finite number");
      check_coordinate(sub.x, sp + "/x"), check_coordinate(sub.y, sp + "/y");
      if (!std::isfinite(sub.yaw_deg)) fail(sp + "/yaw_deg", "expected a finite number");
      if (std::abs(sub.yaw_deg) > kMaxAbsYawDeg) fail(sp + "/yaw_deg", "yaw outside [-360, 360]");
      for (size_t d = 0; d < sub.detections.size(); ++d) {
        const DetectionRef& ref = sub.detections[d];
        const std::string dp = sp + "/detections/" + std::to_string(d);
        if (!known_view(ref.view)) fail(dp + "/0", "unknown view " + std::to_string(ref.view));
        const ViewDetections* vd = fd ? fd->find_view(ref.view) : nullptr;
        const int count = vd ? static_cast<int>(vd->detections.size()) : 0;
        if (ref.index < 0 || ref.index >= count)
          fail(dp + "/1", "unknown detection index " + std::to_string(ref.index) + " in view " +
                              std::to_string(ref.view) + " (the detections file has " +
                              std::to_string(count) + " there)");
        auto [it, inserted] = used.emplace(ref, s);
        if (!inserted)
          fail(dp, "detection [" + std::to_string(ref.view) + ", " + std::to_string(ref.index) +
                       "] is already used by " + fp + "/subjects/" + std::to_string(it->second) +
                       "; a detection belongs to at most one subject");
      }
    }
  }
}

}  // namespace csrd
