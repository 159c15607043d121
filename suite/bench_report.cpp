#include "suite/bench_report.h"

#include <openssl/evp.h>

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>

#include "core/coco.h"
#include "core/dataset_files.h"
#include "core/error.h"
#include "eval/accuracy_curves.h"
#include "eval/metrics_report.h"
#include "suite/report_scripts.h"
#include "suite/report_template.h"

namespace csrd {
namespace fs = std::filesystem;

std::string data_uri(const std::string& bytes, const std::string& mime) {
  std::string b64(4 * ((bytes.size() + 2) / 3) + 1, '\0');
  const int n = EVP_EncodeBlock(reinterpret_cast<unsigned char*>(b64.data()),
                                reinterpret_cast<const unsigned char*>(bytes.data()),
                                static_cast<int>(bytes.size()));
  b64.resize(static_cast<size_t>(n));
  return "data:" + mime + ";base64," + b64;
}

std::string html_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

namespace {

std::string cell(const LeaderboardRow& r, const std::string& column) {
  const auto it = r.metrics.find(column);
  if (it == r.metrics.end() || !std::isfinite(it->second)) return "-";
  return format_value(it->second, 2);
}

// The table cell of a row's provenance; the full text is in leaderboard.md/.csv.
std::string short_source(const LeaderboardRow& r) {
  if (r.kind != "paper") return r.dataset;
  std::string s = r.source;
  if (s.rfind("paper ", 0) == 0) s = s.substr(6);
  const size_t tail = s.find(", original");
  return tail == std::string::npos ? s : s.substr(0, tail);
}

}  // namespace

std::string leaderboard_html(const Leaderboard& b) {
  std::ostringstream out;
  auto section = [&](const std::string& kind, const std::string& heading) {
    out << "<h3>" << html_escape(heading) << "</h3>\n";
    std::vector<const LeaderboardRow*> rows;
    for (const auto& r : b.rows)
      if (r.kind == kind) rows.push_back(&r);
    if (rows.empty()) {
      out << "<p>(none)</p>\n";
      return;
    }
    out << "<div class=\"wide\"><table class=\"board sortable " << kind
        << "\">\n<thead><tr><th>Method</th><th>Source</th>";
    for (const auto& c : b.columns)
      out << "<th title=\"" << (lower_is_better(c) ? "lower is better" : "higher is better")
          << "\">" << html_escape(c) << "</th>";
    out << "</tr></thead>\n<tbody>\n";
    for (const LeaderboardRow* r : rows) {
      out << "<tr><td class=\"method\">" << html_escape(r->method) << "</td><td class=\"src\">"
          << html_escape(short_source(*r)) << "</td>";
      for (const auto& c : b.columns) out << "<td class=\"num\">" << cell(*r, c) << "</td>";
      out << "</tr>\n";
    }
    out << "</tbody></table></div>\n";
  };
  section("paper", "Paper (original CSRD data, as printed; not measured by csrd)");
  section("measured", "Measured by csrd");
  return out.str();
}

namespace {

// First-person images embedded for the drill-down: a cap on the report's size.
constexpr int kMaxReportViewImages = 60;

// Rounded for the report (2 decimals: cm, hundredths of a degree or percentage point);
// NaN and infinities become null.
Json number(double v) { return std::isfinite(v) ? Json(std::round(v * 100) / 100) : Json(); }

// [x, y, yaw_deg] after the leading fields.
Json pose_row(Json row, const Vec2& p, double yaw_deg) {
  row.push_back(number(p.x()));
  row.push_back(number(p.y()));
  row.push_back(number(yaw_deg));
  return row;
}

struct FrameSummary {
  double cam_pos_m, cam_ori_deg, sub_pos_m, sub_ori_deg, f1;
  int cams_missed;
};

// One frame's numbers, as the metrics compute them for a one-frame subset.
FrameSummary summarize(const FrameResult& f) {
  EvalResult one;
  summarize_frames({f}, one);
  return {one.cameras.pos_avg,
          one.cameras.ori_avg_deg,
          one.subjects_id.errors.pos_avg,
          one.subjects_id.errors.ori_avg_deg,
          one.association.frame_mean.f1,
          one.cameras.expected - one.cameras.scored};
}

// The frames whose BEV the report can draw: the first predicted ones, and each method's
// worst frames by camera position error (where a reader looks first).
std::vector<int> drill_down_frames(const BenchResult& result) {
  constexpr int kFirst = 20, kWorstPerMethod = 2;
  std::set<int> frames;
  if (!result.methods.empty())
    for (const FrameResult& f : result.methods.front().result.frames)
      if (f.predicted && static_cast<int>(frames.size()) < kFirst) frames.insert(f.frame);
  for (const MethodOutcome& m : result.methods) {
    std::vector<std::pair<double, int>> by_error;
    for (const FrameResult& f : m.result.frames) {
      const double e = summarize(f).cam_pos_m;
      if (f.predicted && std::isfinite(e)) by_error.push_back({-e, f.frame});
    }
    std::sort(by_error.begin(), by_error.end());
    for (int k = 0; k < kWorstPerMethod && k < static_cast<int>(by_error.size()); ++k)
      frames.insert(by_error[k].second);
  }
  return {frames.begin(), frames.end()};
}

// The truth of a frame in the ego frame of `reference_view` (x forward, y left): cameras
// [view, x, y, yaw_deg] (the reference at the origin), subjects [id, x, y, yaw_deg, visible].
Json bev_truth_json(const EgoTruth& truth) {
  Json cameras = Json::array(), subjects = Json::array();
  cameras.push_back(pose_row({truth.reference_view}, Vec2::Zero(), 0.0));
  for (const TrueCamera& c : truth.cameras)
    cameras.push_back(pose_row({c.view}, c.pose.position, c.pose.yaw_deg));
  for (const TrueSubject& s : truth.subjects) {
    Json row = pose_row({s.id}, s.pose.position, s.pose.yaw_deg);
    row.push_back(s.visible);
    subjects.push_back(row);
  }
  return {{"cameras", cameras}, {"subjects", subjects}};
}

// A method's prediction of a frame in its reference view's ego frame: cameras
// [view, x, y, yaw_deg], camera errors [view, pos_m, ori_deg], subjects [x, y, yaw_deg,
// detections], matches [predicted subject index, true subject id, pos_m], detections
// [view, detection index, predicted subject index].
Json bev_prediction_json(const FramePrediction* prediction, const FrameResult& result) {
  Json cameras = Json::array(), errors = Json::array(), subjects = Json::array(),
       matches = Json::array(), assignment = Json::array();
  if (prediction) {
    cameras.push_back(pose_row({prediction->reference_view}, Vec2::Zero(), 0.0));
    for (const PredictedCamera& c : prediction->cameras)
      if (c.view != prediction->reference_view)
        cameras.push_back(pose_row({c.view}, Vec2(c.x, c.y), c.yaw_deg));
    for (size_t k = 0; k < prediction->subjects.size(); ++k) {
      const PredictedSubject& s = prediction->subjects[k];
      Json row = pose_row(Json::array(), Vec2(s.x, s.y), s.yaw_deg);
      row.push_back(static_cast<int>(s.detections.size()));
      subjects.push_back(row);
      for (const DetectionRef& r : s.detections)
        assignment.push_back({r.view, r.index, static_cast<int>(k)});
    }
  }
  for (const CameraError& e : result.cameras)
    if (e.error.scored) errors.push_back({e.view, number(e.error.pos), number(e.error.ori_deg)});
  for (const SubjectError& e : result.match.matched)
    matches.push_back({e.predicted_index, e.gt_id, number(e.error.pos)});
  return {{"reference_view", result.reference_view},
          {"cameras", cameras},
          {"camera_errors", errors},
          {"subjects", subjects},
          {"matches", matches},
          {"detections", assignment}};
}

// An image file as a JPEG data URI, scaled down to `max_width` px (the FPV sheets at 1600,
// the drill-down's first-person views at 480).
std::string jpeg_data_uri(const fs::path& file, int max_width, int quality) {
  cv::Mat image = cv::imread(file.string(), cv::IMREAD_COLOR);
  if (image.empty()) throw InputError(file.string(), "", "cannot read the image");
  if (image.cols > max_width)
    cv::resize(image, image, cv::Size(max_width, std::max(1, image.rows * max_width / image.cols)),
               0, 0, cv::INTER_AREA);
  std::vector<uchar> jpeg;
  cv::imencode(".jpg", image, jpeg, {cv::IMWRITE_JPEG_QUALITY, quality});
  return data_uri(std::string(jpeg.begin(), jpeg.end()), "image/jpeg");
}

std::string replace_all(std::string s, const std::string& key, const std::string& value) {
  for (size_t at = s.find(key); at != std::string::npos; at = s.find(key, at + value.size()))
    s.replace(at, key.size(), value);
  return s;
}

// One pass over the template: every @KEY@ (capitals and _) becomes its value, so a value
// that contains a key's spelling stays as it is. Unknown keys are a bug of the template.
std::string substitute_keys(const std::string& page,
                            const std::map<std::string, std::string>& values) {
  std::string out;
  out.reserve(page.size());
  size_t pos = 0;
  while (true) {
    const size_t at = page.find('@', pos);
    if (at == std::string::npos) break;
    size_t end = at + 1;
    while (end < page.size() &&
           (std::isupper(static_cast<unsigned char>(page[end])) || page[end] == '_'))
      ++end;
    if (end < page.size() && page[end] == '@' && end > at + 1) {
      const auto it = values.find(page.substr(at + 1, end - at - 1));
      CSRD_CHECK(it != values.end(), "report template key " + page.substr(at, end - at + 1));
      out.append(page, pos, at - pos).append(it->second);
      pos = end + 1;
    } else {
      out.append(page, pos, end - pos);
      pos = end;
    }
  }
  return out.append(page, pos, std::string::npos);
}

}  // namespace

Json report_data(const BenchResult& result, const Leaderboard& board, const EvalData& data,
                 const std::string& command, const fs::path& figures_dir) {
  const std::map<int, FrameAnnotation>& annotations = data.annotations;
  Json d;
  d["title"] = board.title;
  d["dataset_id"] = result.dataset_id;
  d["command"] = command;
  Json columns = Json::array();
  for (const std::string& c : board.columns)
    columns.push_back({{"name", c}, {"lower_is_better", lower_is_better(c)}});
  d["columns"] = columns;
  Json rows = Json::array();
  for (const LeaderboardRow& r : board.rows) {
    Json metrics = Json::object();
    for (const std::string& c : board.columns)
      if (const auto it = r.metrics.find(c); it != r.metrics.end()) metrics[c] = number(it->second);
    rows.push_back({{"method", r.method},
                    {"kind", r.kind},
                    {"source", short_source(r)},
                    {"metrics", metrics}});
  }
  d["rows"] = rows;

  // Columns per method (the page expands them into rows): every 5th threshold of the
  // curves (0.05 m and 0.5 deg apart), one entry per frame.
  Json methods = Json::array(), curves = Json::array(), frames = Json::object();
  for (const MethodOutcome& m : result.methods) {
    methods.push_back(m.name);
    const AccuracyCurves c = accuracy_curves(m.result);
    auto every_fifth = [](const std::vector<double>& v) {
      Json out = Json::array();
      for (size_t i = 0; i < v.size(); i += 5) out.push_back(number(v[i]));
      return out;
    };
    for (size_t s = 0; s < AccuracyCurves::kSeries.size(); ++s) {
      curves.push_back({{"method", m.name},
                        {"axis", "position"},
                        {"series", AccuracyCurves::kSeries[s]},
                        {"threshold", every_fifth(c.position_m)},
                        {"percent", every_fifth(c.position_percent[s])}});
      curves.push_back({{"method", m.name},
                        {"axis", "orientation"},
                        {"series", AccuracyCurves::kSeries[s]},
                        {"threshold", every_fifth(c.orientation_deg)},
                        {"percent", every_fifth(c.orientation_percent[s])}});
    }
    Json columns;
    for (const char* k : {"frame", "predicted", "cam_pos_m", "cam_ori_deg", "cams_missed",
                          "sub_pos_m", "sub_ori_deg", "f1"})
      columns[k] = Json::array();
    for (const FrameResult& f : m.result.frames) {
      const FrameSummary s = summarize(f);
      columns["frame"].push_back(f.frame);
      columns["predicted"].push_back(f.predicted);
      columns["cam_pos_m"].push_back(number(s.cam_pos_m));
      columns["cam_ori_deg"].push_back(number(s.cam_ori_deg));
      columns["cams_missed"].push_back(s.cams_missed);
      columns["sub_pos_m"].push_back(number(s.sub_pos_m));
      columns["sub_ori_deg"].push_back(number(s.sub_ori_deg));
      columns["f1"].push_back(number(s.f1));
    }
    frames[m.name] = columns;
  }
  d["methods"] = methods;
  d["curves"] = curves;
  d["frames"] = frames;

  Json bev = Json::object();
  for (const int frame : drill_down_frames(result)) {
    const auto ann = annotations.find(frame);
    if (ann == annotations.end()) continue;
    Json truth = Json::object(), per_method = Json::object();
    for (const MethodOutcome& m : result.methods) {
      const auto fr = std::find_if(m.result.frames.begin(), m.result.frames.end(),
                                   [&](const FrameResult& f) { return f.frame == frame; });
      if (fr == m.result.frames.end()) continue;
      const FramePrediction* prediction = m.predicted.find_frame(frame);
      const std::string ref = std::to_string(fr->reference_view);
      if (!truth.contains(ref)) truth[ref] = bev_truth_json(frame_truth(ann->second, prediction));
      per_method[m.name] = bev_prediction_json(prediction, *fr);
    }
    bev[std::to_string(frame)] = {{"truth", truth}, {"methods", per_method}};
  }
  d["bev"] = bev;

  // The first-person views of the drill-down frames, within an image budget: each image at
  // 480 px wide, its detections in full-size pixels ([x1, y1, x2, y2, score, true id,
  // [[u, v] or null per joint]]).
  Json views = Json::object();
  int images = 0;
  for (const auto& [frame_key, entry] : bev.items()) {
    const int frame = std::stoi(frame_key);
    const FrameDetections* detections = data.detections.find_frame(frame);
    const FrameDetectionIds* ids = data.ids.find_frame(frame);
    const auto ann = annotations.find(frame);
    if (!detections || ann == annotations.end()) continue;
    Json frame_views = Json::array();
    for (const CameraAnnotation& camera : ann->second.cameras) {
      if (images >= kMaxReportViewImages) break;
      const auto image = dataset_image_path(result.dataset_dir, data.manifest, frame,
                                            "view" + std::to_string(camera.view));
      if (!image || !fs::exists(*image)) continue;
      Json v = {{"view", camera.view},
                {"width", camera.camera.width},
                {"height", camera.camera.height},
                {"url", jpeg_data_uri(*image, 480, 75)}};
      Json rows = Json::array();
      if (const ViewDetections* vd = detections->find_view(camera.view))
        for (size_t i = 0; i < vd->detections.size(); ++i) {
          const Detection& det = vd->detections[i];
          Json joints = Json::array();
          for (const DetectedKeypoint& k : det.keypoints)
            joints.push_back(k.conf > 0 ? Json({number(k.u), number(k.v)}) : Json());
          rows.push_back({number(det.bbox[0]), number(det.bbox[1]), number(det.bbox[2]),
                          number(det.bbox[3]), number(det.bbox[4]),
                          ids ? ids->id_of(camera.view, static_cast<int>(i)) : 0, joints});
        }
      v["detections"] = rows;
      frame_views.push_back(v);
      ++images;
    }
    if (!frame_views.empty()) views[frame_key] = frame_views;
  }
  d["views"] = views;
  Json skeleton = Json::array();
  for (const auto& [a, b] : coco_skeleton_1based()) skeleton.push_back({a - 1, b - 1});
  d["skeleton"] = skeleton;

  Json sheets = Json::object();
  if (fs::exists(figures_dir))
    for (const auto& e : fs::directory_iterator(figures_dir)) {
      const std::string name = e.path().filename().string();
      if (name.rfind("sheet_", 0) != 0 || e.path().extension() != ".png") continue;
      sheets[std::to_string(std::stoi(e.path().stem().string().substr(6)))] =
          jpeg_data_uri(e.path(), 1600, 85);
    }
  d["sheets"] = sheets;
  Json stages = Json::array();
  for (const StageTiming& s : result.stages)
    stages.push_back({{"stage", s.stage},
                      {"seconds", std::round(s.seconds * 10) / 10},
                      {"cached", s.cached},
                      {"detail", s.detail}});
  d["stages"] = stages;
  return d;
}

void write_bench_report_html(const BenchResult& result, const Leaderboard& board,
                             const EvalData& eval_data, const std::string& command,
                             const fs::path& figures_dir, const fs::path& html) {
  const Json data = report_data(result, board, eval_data, command, figures_dir);
  const std::optional<ReportScripts> scripts = read_report_scripts();
  std::string libraries;
  if (scripts)
    libraries = "<script>" + scripts->vega + "\n</script>\n<script>" + scripts->vega_lite +
                "\n</script>\n<script>" + scripts->vega_embed + "\n</script>\n";
  std::ostringstream methods_table;
  methods_table << "<table class=\"sortable\"><thead><tr><th>method</th><th>frames "
                   "predicted</th><th>metrics</th></tr></thead><tbody>\n";
  for (const MethodOutcome& m : result.methods) {
    const std::string rel = fs::relative(m.metrics_file, html.parent_path()).string();
    methods_table << "<tr><td>" << html_escape(m.name) << (m.user ? " (submission)" : "")
                  << "</td><td class=\"num\">" << m.result.frames_predicted << " / "
                  << m.result.frames_expected << "</td><td><a href=\"" << html_escape(rel) << "\">"
                  << html_escape(rel) << "</a></td></tr>\n";
  }
  methods_table << "</tbody></table>\n";
  // Inside <script type="application/json">, "</" would end the element early.
  const std::string json = replace_all(data.dump(), "</", "<\\/");
  const std::map<std::string, std::string> values = {
      {"TITLE", html_escape("csrd bench: " + board.title)},
      {"DATASET", html_escape(result.dataset_id)},
      {"DATASET_DIR", html_escape(result.dataset_dir.string())},
      {"DETECTIONS", html_escape(result.detections.string())},
      {"COMMAND", html_escape(command)},
      {"NOTE", html_escape(board.note)},
      {"LEADERBOARD", leaderboard_html(board)},
      {"STATISTICS", statistics_html(result.dataset_statistics)},
      {"METHODS", methods_table.str()},
      {"LIBRARY_VERSIONS", scripts ? html_escape(scripts->versions) : "not installed"},
      {"INSTALL_DIR", html_escape(report_scripts_dir().string())},
      {"LIBRARIES", libraries},
      {"DATA", json}};
  const std::string page = substitute_keys(kReportTemplate, values);
  write_file_atomic(html, page);
}

}  // namespace csrd
