#include "eval/plots.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "core/coco.h"
#include "core/error.h"
#include "eval/accuracy_curves.h"
#include "eval/error_stats.h"

namespace csrd {

namespace {
const cv::Scalar kWhite(255, 255, 255), kBlack(0, 0, 0), kGrid(225, 225, 225),
    kGridMajor(190, 190, 190), kTruth(40, 40, 40), kMissed(150, 150, 150), kCamPred(40, 40, 220),
    kCamTrue(60, 140, 40), kText(30, 30, 30);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

cv::Scalar bgr(const Rgb8& c) { return cv::Scalar(c.b, c.g, c.r); }

void text(cv::Mat& img, const std::string& s, cv::Point p, double scale = 0.5,
          const cv::Scalar& colour = kText, int thickness = 1) {
  cv::putText(img, s, p, kFont, scale, colour, thickness, cv::LINE_AA);
}

void write_png(const std::filesystem::path& png, const cv::Mat& img) {
  if (!png.parent_path().empty()) std::filesystem::create_directories(png.parent_path());
  if (!cv::imwrite(png.string(), img)) throw InputError(png.string(), "", "cannot write PNG");
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof(b), f, v);
  return b;
}

// Horizontal field of view of a camera (deg) from its intrinsics.
double hfov_deg(const PinholeCamera& c) {
  return c.K(0, 0) > 0 ? rad_to_deg(2.0 * std::atan(0.5 * c.width / c.K(0, 0))) : 60.0;
}

// Ego BEV (x forward, y left) -> image: forward is up, left is left.
struct BevMap {
  double scale = 20.0;  // px per meter
  cv::Point2d origin;   // pixel of (0, 0)
  cv::Point operator()(const Vec2& p) const {
    return cv::Point(static_cast<int>(std::lround(origin.x - p.y() * scale)),
                     static_cast<int>(std::lround(origin.y - p.x() * scale)));
  }
  cv::Point2d dir(double yaw_deg) const {  // image direction of a heading
    const Vec2 h = heading_vector(yaw_deg);
    return {-h.y(), -h.x()};
  }
};

void wedge(cv::Mat& img, const BevMap& m, const Pose2& pose, double fov_deg, double radius_m,
           const cv::Scalar& colour, bool filled) {
  std::vector<cv::Point> pts = {m(pose.position)};
  for (int i = 0; i <= 16; ++i) {
    const double a = pose.yaw_deg - fov_deg / 2 + fov_deg * i / 16.0;
    pts.push_back(m(pose.position + radius_m * heading_vector(a)));
  }
  if (filled) {
    cv::Mat overlay = img.clone();
    cv::fillPoly(overlay, std::vector<std::vector<cv::Point>>{pts}, colour, cv::LINE_AA);
    cv::addWeighted(overlay, 0.25, img, 0.75, 0, img);
  }
  cv::polylines(img, std::vector<std::vector<cv::Point>>{pts}, true, colour, 2, cv::LINE_AA);
}

void facing_arrow(cv::Mat& img, const BevMap& m, const Pose2& pose, const cv::Scalar& colour,
                  double length_m) {
  cv::arrowedLine(img, m(pose.position), m(pose.position + length_m * heading_vector(pose.yaw_deg)),
                  colour, 2, cv::LINE_AA, 0, 0.35);
}

// Legend entries drawn by a small sample function each.
struct LegendItem {
  std::string label;
  std::function<void(cv::Mat&, cv::Point)> sample;
};

void legend(cv::Mat& img, cv::Point top_left, const std::vector<LegendItem>& items) {
  const int row = 26, width = 250;
  cv::Rect box(top_left.x, top_left.y, width, row * static_cast<int>(items.size()) + 12);
  cv::rectangle(img, box, kWhite, cv::FILLED);
  cv::rectangle(img, box, kGridMajor, 1);
  for (size_t i = 0; i < items.size(); ++i) {
    const cv::Point c(top_left.x + 22, top_left.y + 20 + row * static_cast<int>(i));
    items[i].sample(img, c);
    text(img, items[i].label, {c.x + 26, c.y + 5}, 0.48);
  }
}

// Predicted subject index of every detection of a frame (-1 = unused).
std::map<std::pair<int, int>, int> owner_of(const FramePrediction* p) {
  std::map<std::pair<int, int>, int> o;
  if (!p) return o;
  for (size_t s = 0; s < p->subjects.size(); ++s)
    for (const auto& d : p->subjects[s].detections) o[{d.view, d.index}] = static_cast<int>(s);
  return o;
}
}  // namespace

Rgb8 subject_colour(int i) {
  // Distinct, print-friendly colours (Tableau 20 order: strong first, then light).
  static const Rgb8 kPalette[] = {{31, 119, 180},  {255, 127, 14},  {44, 160, 44},   {214, 39, 40},
                                 {148, 103, 189}, {140, 86, 75},   {227, 119, 194}, {188, 189, 34},
                                 {23, 190, 207},  {174, 199, 232}, {255, 187, 120}, {152, 223, 138},
                                 {255, 152, 150}, {197, 176, 213}, {196, 156, 148}, {247, 182, 210},
                                 {219, 219, 141}, {158, 218, 229}, {127, 127, 127}, {57, 59, 121}};
  if (i < 0) return {160, 160, 160};
  return kPalette[i % (sizeof(kPalette) / sizeof(kPalette[0]))];
}

void plot_bev(const FrameAnnotation& ann, const FramePrediction* pred, const FrameResult& res,
              const std::filesystem::path& png) {
  const EgoTruth truth = ego_truth(ann, res.reference_view);
  // Extent: the truth, plus predictions up to 6 m beyond it; predictions farther away
  // (wild outliers) are drawn clipped to the border so they do not shrink the figure.
  double lo_x = 0, hi_x = 0, lo_y = 0, hi_y = 0;
  auto grow = [&](const Vec2& p) {
    lo_x = std::min(lo_x, p.x());
    hi_x = std::max(hi_x, p.x());
    lo_y = std::min(lo_y, p.y());
    hi_y = std::max(hi_y, p.y());
  };
  for (const auto& c : truth.cameras) grow(c.pose.position);
  for (const auto& s : truth.subjects) grow(s.pose.position);
  const double t_lo_x = lo_x - 6, t_hi_x = hi_x + 6, t_lo_y = lo_y - 6, t_hi_y = hi_y + 6;
  auto near_truth = [&](const Vec2& p) {
    return p.x() >= t_lo_x && p.x() <= t_hi_x && p.y() >= t_lo_y && p.y() <= t_hi_y;
  };
  int off_plot = 0;
  if (pred) {
    for (const auto& c : pred->cameras)
      near_truth(Vec2(c.x, c.y)) ? grow(Vec2(c.x, c.y)) : void(++off_plot);
    for (const auto& s : pred->subjects)
      near_truth(Vec2(s.x, s.y)) ? grow(Vec2(s.x, s.y)) : void(++off_plot);
  }
  const double span = std::max({hi_x - lo_x, hi_y - lo_y, 6.0}) + 4.0;
  const int plot = 860, legend_w = 290, top = 50, w = plot + legend_w, h = plot + top + 40;
  cv::Mat img(h, w, CV_8UC3, kWhite);
  BevMap m;
  m.scale = plot / span;
  const Vec2 centre((lo_x + hi_x) / 2, (lo_y + hi_y) / 2);
  m.origin =
      cv::Point2d(plot / 2.0 + centre.y() * m.scale, top + plot / 2.0 + centre.x() * m.scale);

  const double half = span / 2 - 1.0;
  auto clip = [&](const Vec2& p) {
    return Vec2(std::clamp(p.x(), centre.x() - half, centre.x() + half),
                std::clamp(p.y(), centre.y() - half, centre.y() + half));
  };

  // Metre grid (major lines every 5 m, labelled).
  const double step = span > 60 ? 5.0 : 1.0;
  const double x0 = std::floor((centre.x() - span / 2) / step) * step;
  const double y0 = std::floor((centre.y() - span / 2) / step) * step;
  cv::Rect area(0, top, plot, plot);
  for (double v = x0; v <= centre.x() + span / 2 + 1e-9; v += step) {
    const bool major = std::fmod(std::abs(v), 5.0) < 1e-6;
    const int y = m(Vec2(v, 0)).y;
    if (y < top || y > top + plot) continue;
    cv::line(img, {0, y}, {plot, y}, major ? kGridMajor : kGrid, 1);
    if (major) text(img, fmt("%.0f", v), {4, y - 3}, 0.4, kMissed);
  }
  for (double v = y0; v <= centre.y() + span / 2 + 1e-9; v += step) {
    const bool major = std::fmod(std::abs(v), 5.0) < 1e-6;
    const int x = m(Vec2(0, v)).x;
    if (x < 0 || x > plot) continue;
    cv::line(img, {x, top}, {x, top + plot}, major ? kGridMajor : kGrid, 1);
    if (major) text(img, fmt("%.0f", v), {x + 3, top + plot - 5}, 0.4, kMissed);
  }
  cv::rectangle(img, area, kGridMajor, 1);
  const double r_cam = std::max(1.5, span / 14), r_arrow = std::max(0.8, span / 30);
  const int dot = std::max(4, static_cast<int>(0.22 * m.scale));

  // True cameras (green outline wedges), the reference at the origin.
  std::map<int, double> fov;
  for (const auto& c : ann.cameras) fov[c.view] = hfov_deg(c.camera);
  wedge(img, m, Pose2{}, fov[truth.reference_view], r_cam, kCamTrue, false);
  text(img, "C" + std::to_string(truth.reference_view) + " (ref)", m(Vec2(0, 0)) + cv::Point(8, 18),
       0.5, kCamTrue);
  for (const auto& c : truth.cameras) {
    wedge(img, m, c.pose, fov[c.view], r_cam, kCamTrue, false);
    text(img, "C" + std::to_string(c.view), m(c.pose.position) + cv::Point(8, 18), 0.5, kCamTrue);
  }
  // Predicted cameras (red filled wedges) with a line to their truth.
  for (const auto& e : res.cameras) {
    if (!e.error.scored) continue;
    const Pose2 p{clip(e.predicted.position), e.predicted.yaw_deg};
    cv::line(img, m(p.position), m(e.truth.position), kCamPred, 1, cv::LINE_AA);
    wedge(img, m, p, fov[e.view], r_cam, kCamPred, true);
    text(img, "C" + std::to_string(e.view) + "'", m(p.position) + cv::Point(8, -8), 0.5, kCamPred);
  }

  // Subjects: truth as dark rings (grey when no prediction matched them), predictions
  // as coloured dots with a line to the matched truth; unmatched predictions crossed.
  std::map<int, int> matched_truth;  // gt id -> predicted index
  std::map<int, const SubjectError*> match_of;
  for (const auto& e : res.match.matched) {
    matched_truth[e.gt_id] = e.predicted_index;
    match_of[e.predicted_index] = &e;
  }
  for (const auto& s : truth.subjects) {
    const bool hit = matched_truth.count(s.id) > 0;
    const cv::Scalar c = hit ? kTruth : kMissed;
    facing_arrow(img, m, s.pose, c, r_arrow);
    cv::circle(img, m(s.pose.position), dot, c, 2, cv::LINE_AA);
    text(img, std::to_string(s.id), m(s.pose.position) + cv::Point(dot + 2, dot + 10), 0.4, c);
  }
  if (pred) {
    for (size_t i = 0; i < pred->subjects.size(); ++i) {
      const auto& s = pred->subjects[i];
      const Pose2 pose{clip(Vec2(s.x, s.y)), s.yaw_deg};
      const cv::Scalar c = bgr(subject_colour(static_cast<int>(i)));
      auto it = match_of.find(static_cast<int>(i));
      if (it != match_of.end())
        cv::line(img, m(pose.position), m(it->second->truth.position), c, 2, cv::LINE_AA);
      facing_arrow(img, m, pose, c, r_arrow);
      cv::circle(img, m(pose.position), dot, c, cv::FILLED, cv::LINE_AA);
      if (it == match_of.end()) {  // false positive
        const cv::Point p = m(pose.position);
        cv::line(img, p + cv::Point(-dot - 3, -dot - 3), p + cv::Point(dot + 3, dot + 3), kBlack,
                 2);
        cv::line(img, p + cv::Point(-dot - 3, dot + 3), p + cv::Point(dot + 3, -dot - 3), kBlack,
                 2);
      }
    }
  }

  // Title, axis note, legend and numbers.
  std::ostringstream title;
  title << "frame " << ann.frame << "  BEV of view " << truth.reference_view
        << (pred ? "" : "  (no prediction)");
  text(img, title.str(), {10, 32}, 0.75, kText, 2);
  std::string foot = "up = forward (x), left = left (y) of view " +
                     std::to_string(truth.reference_view) + "; grid " + fmt("%.0f m", step) +
                     ", labels every 5 m";
  if (off_plot)
    foot += "; " + std::to_string(off_plot) + " prediction(s) far off, drawn at the border";
  text(img, foot, {10, h - 14}, 0.5, kMissed);
  const cv::Point lg(plot + 20, top);
  legend(img, lg,
         {{"true camera + FOV",
           [](cv::Mat& im, cv::Point c) {
             cv::rectangle(im, c + cv::Point(-10, -7), c + cv::Point(10, 7), kCamTrue, 2);
           }},
          {"predicted camera",
           [](cv::Mat& im, cv::Point c) {
             cv::rectangle(im, c + cv::Point(-10, -7), c + cv::Point(10, 7), kCamPred, cv::FILLED);
           }},
          {"true subject + facing",
           [](cv::Mat& im, cv::Point c) { cv::circle(im, c, 6, kTruth, 2, cv::LINE_AA); }},
          {"true subject, missed",
           [](cv::Mat& im, cv::Point c) { cv::circle(im, c, 6, kMissed, 2, cv::LINE_AA); }},
          {"predicted subject",
           [](cv::Mat& im, cv::Point c) {
             cv::circle(im, c, 6, bgr(subject_colour(0)), cv::FILLED, cv::LINE_AA);
           }},
          {"match to truth (<2 m)",
           [](cv::Mat& im, cv::Point c) {
             cv::line(im, c + cv::Point(-12, 0), c + cv::Point(12, 0), bgr(subject_colour(1)), 2);
           }},
          {"false positive", [](cv::Mat& im, cv::Point c) {
             cv::circle(im, c, 6, bgr(subject_colour(2)), cv::FILLED, cv::LINE_AA);
             cv::line(im, c + cv::Point(-8, -8), c + cv::Point(8, 8), kBlack, 2);
             cv::line(im, c + cv::Point(-8, 8), c + cv::Point(8, -8), kBlack, 2);
           }}});
  EvalResult one;
  summarize_frames({res}, one);
  int y = top + 7 * 26 + 50;
  auto stat = [&](const std::string& s) {
    text(img, s, {plot + 24, y}, 0.5);
    y += 24;
  };
  stat("this frame:");
  stat("cameras " + std::to_string(one.cameras.scored) + " of " +
       std::to_string(one.cameras.expected) + " output");
  stat("  error " + fmt("%.2f m", one.cameras.pos_avg) + ", " +
       fmt("%.1f deg", one.cameras.ori_avg_deg));
  stat("subjects matched " + std::to_string(one.subjects_match.matched) + " of " +
       std::to_string(one.subjects_match.gt));
  stat("  FP " + std::to_string(one.subjects_match.false_positives) + ", FN " +
       std::to_string(one.subjects_match.false_negatives));
  stat("  error " + fmt("%.2f m", one.subjects_match.errors.pos_avg) + ", " +
       fmt("%.1f deg", one.subjects_match.errors.ori_avg_deg));
  stat("association F1 " + fmt("%.1f %%", one.association.frame_mean.f1));
  write_png(png, img);
}

namespace {
cv::Mat fpv_image(const FrameAnnotation& ann, const FrameDetections& dets,
                  const FrameDetectionIds* ids, const FramePrediction* pred, int view,
                  const std::filesystem::path& image) {
  const CameraAnnotation* cam = ann.find_camera(view);
  CSRD_CHECK(cam != nullptr, "view without camera");
  cv::Mat img;
  if (!image.empty() && std::filesystem::exists(image)) img = cv::imread(image.string());
  const bool have_image = !img.empty();
  if (!have_image)
    img = cv::Mat(cam->camera.height, cam->camera.width, CV_8UC3, cv::Scalar(128, 128, 128));
  const double s = std::max(1.0, img.cols / 640.0);  // line widths for big images
  const int t = static_cast<int>(std::lround(2 * s));
  const auto owner = owner_of(pred);
  const ViewDetections* vd = dets.find_view(view);
  const auto& skeleton = coco_skeleton_1based();
  if (vd) {
    for (size_t k = 0; k < vd->detections.size(); ++k) {
      const Detection& d = vd->detections[k];
      auto it = owner.find({view, static_cast<int>(k)});
      const int subject = it == owner.end() ? -1 : it->second;
      const cv::Scalar c = bgr(subject_colour(subject));
      cv::rectangle(img, cv::Point(int(d.bbox[0]), int(d.bbox[1])),
                    cv::Point(int(d.bbox[2]), int(d.bbox[3])), c, t, cv::LINE_AA);
      for (const auto& [a, b] : skeleton) {
        const auto& p = d.keypoints[a - 1];
        const auto& q = d.keypoints[b - 1];
        if (p.conf < 0.05 || q.conf < 0.05) continue;
        cv::line(img, cv::Point2d(p.u, p.v), cv::Point2d(q.u, q.v), c, t, cv::LINE_AA);
      }
      for (const auto& p : d.keypoints)
        if (p.conf >= 0.05)
          cv::circle(img, cv::Point2d(p.u, p.v), t + 1, c, cv::FILLED, cv::LINE_AA);
      // Label: predicted subject and, for checking, the true id.
      const int gt = ids ? ids->id_of(view, static_cast<int>(k)) : 0;
      std::string label = (subject >= 0 ? "S" + std::to_string(subject) : std::string("-")) + "(" +
                          (gt > 0 ? std::to_string(gt) : std::string("FP")) + ")";
      const cv::Point at(int(d.bbox[0]), std::max(int(14 * s), int(d.bbox[1]) - 4));
      int base = 0;
      const cv::Size sz = cv::getTextSize(label, kFont, 0.45 * s, 1, &base);
      cv::rectangle(img, at + cv::Point(0, 3), at + cv::Point(sz.width + 2, -sz.height - 3), c,
                    cv::FILLED);
      text(img, label, at + cv::Point(1, 0), 0.45 * s, kWhite, std::max(1, t / 2));
    }
  }
  std::string title =
      "view " + std::to_string(view) + (view == (pred ? pred->reference_view : 1) ? " (ref)" : "");
  if (!have_image) title += ", no image";
  cv::rectangle(img, cv::Point(0, 0), cv::Point(img.cols, int(30 * s)), cv::Scalar(50, 50, 50),
                cv::FILLED);
  text(img, title + "   S<k>(id): predicted subject (true id)", {8, int(21 * s)}, 0.55 * s, kWhite,
       std::max(1, t / 2));
  return img;
}

std::filesystem::path image_of(const std::filesystem::path& root, int view, int frame) {
  char stem[16];
  std::snprintf(stem, sizeof(stem), "%06d", frame);
  for (const char* ext : {".jpg", ".png"}) {
    const auto p = root / "images" / ("view" + std::to_string(view)) / (std::string(stem) + ext);
    if (std::filesystem::exists(p)) return p;
  }
  return {};
}
}  // namespace

std::vector<std::filesystem::path> write_frame_figures(const EvalData& data,
                                                       const EvalResult& result, int frame,
                                                       const std::filesystem::path& root,
                                                       const std::filesystem::path& dir) {
  auto fr = std::find_if(result.frames.begin(), result.frames.end(),
                         [&](const FrameResult& f) { return f.frame == frame; });
  if (fr == result.frames.end())
    throw InputError("command line", "--frame",
                     "frame " + std::to_string(frame) + " was not scored (not in the split)");
  const FrameAnnotation& ann = data.annotations.at(frame);
  const FramePrediction* pred = data.predictions.find_frame(frame);
  const FrameDetections* dets = data.detections.find_frame(frame);
  const FrameDetectionIds* ids = data.ids.find_frame(frame);
  std::vector<std::filesystem::path> out;
  std::filesystem::create_directories(dir);
  const std::string stem = std::to_string(frame);
  const auto bev = dir / ("bev_" + stem + ".png");
  plot_bev(ann, pred, *fr, bev);
  out.push_back(bev);
  std::vector<cv::Mat> tiles;
  for (const auto& cam : ann.cameras) {
    const cv::Mat img = fpv_image(ann, *dets, ids, pred, cam.view, image_of(root, cam.view, frame));
    const auto png = dir / ("fpv_" + stem + "_view" + std::to_string(cam.view) + ".png");
    write_png(png, img);
    out.push_back(png);
    cv::Mat small;
    const double f = 480.0 / img.cols;
    cv::resize(img, small, cv::Size(), f, f, cv::INTER_AREA);
    tiles.push_back(small);
  }
  // Contact sheet: the views in rows of up to 3, the BEV below them.
  cv::Mat bev_img = cv::imread(bev.string());
  if (!tiles.empty() && !bev_img.empty()) {
    const int th = tiles.front().rows;
    const int cols = std::min<int>(3, tiles.size());
    const int rows = (static_cast<int>(tiles.size()) + cols - 1) / cols;
    int cell_w = 0;
    for (const auto& t : tiles) cell_w = std::max(cell_w, t.cols);
    const int sheet_w = cols * (cell_w + 6) + 6;
    cv::Mat bev_small;
    const double f = std::min(double(sheet_w - 12) / bev_img.cols, 2.0 * th / bev_img.rows);
    cv::resize(bev_img, bev_small, cv::Size(), f, f, cv::INTER_AREA);
    cv::Mat sheet(rows * (th + 6) + 46 + bev_small.rows, sheet_w, CV_8UC3, kWhite);
    text(sheet, "frame " + stem + ": all views (boxes and skeletons coloured by predicted subject)",
         {8, 27}, 0.7, kText, 2);
    for (size_t i = 0; i < tiles.size(); ++i) {
      const int r = static_cast<int>(i) / cols, c = static_cast<int>(i) % cols;
      tiles[i].copyTo(sheet(cv::Rect(6 + c * (cell_w + 6), 40 + r * (th + 6), tiles[i].cols, th)));
    }
    bev_small.copyTo(sheet(cv::Rect((sheet_w - bev_small.cols) / 2, 40 + rows * (th + 6),
                                    bev_small.cols, bev_small.rows)));
    const auto png = dir / ("sheet_" + stem + ".png");
    write_png(png, sheet);
    out.push_back(png);
  }
  return out;
}

namespace {
struct Curve {
  std::string label;
  cv::Scalar colour;
  std::vector<double> y;  // percent
};

void draw_curves(const std::string& title, const std::string& xlabel, double xmax, double xtick,
                 const std::vector<double>& xs, const std::vector<Curve>& curves,
                 const std::vector<double>& marks, const std::filesystem::path& png) {
  const int w = 900, h = 560, l = 80, r = 30, t = 50, b = 70;
  cv::Mat img(h, w, CV_8UC3, kWhite);
  const int pw = w - l - r, ph = h - t - b;
  auto px = [&](double x, double y) {
    return cv::Point(l + static_cast<int>(std::lround(x / xmax * pw)),
                     t + ph - static_cast<int>(std::lround(y / 100.0 * ph)));
  };
  for (double x = 0; x <= xmax + 1e-9; x += xtick) {
    cv::line(img, px(x, 0), px(x, 100), kGrid, 1);
    cv::line(img, px(x, 0), px(x, 0) + cv::Point(0, 6), kText, 1);
    const std::string s = fmt(xtick < 1 ? "%.1f" : "%.0f", x);
    text(img, s, px(x, 0) + cv::Point(-10, 24), 0.5);
  }
  for (int y = 0; y <= 100; y += 20) {
    cv::line(img, px(0, y), px(xmax, y), kGrid, 1);
    cv::line(img, px(0, y), px(0, y) + cv::Point(-6, 0), kText, 1);
    text(img, std::to_string(y), px(0, y) + cv::Point(-42, 5), 0.5);
  }
  for (double mk : marks)  // the paper's thresholds
    for (int y = 0; y < 100; y += 4) cv::line(img, px(mk, y), px(mk, y + 2), kGridMajor, 1);
  cv::rectangle(img, px(0, 100), px(xmax, 0), kText, 1);
  for (const auto& c : curves) {
    std::vector<cv::Point> pts;
    for (size_t i = 0; i < xs.size(); ++i)
      if (std::isfinite(c.y[i])) pts.push_back(px(xs[i], c.y[i]));
    if (pts.size() > 1) cv::polylines(img, pts, false, c.colour, 2, cv::LINE_AA);
  }
  text(img, title, {l, 32}, 0.7, kText, 2);
  text(img, xlabel, {l + pw / 2 - 80, h - 20}, 0.6);
  cv::Mat rot(220, 30, CV_8UC3, kWhite);  // rotated y label
  cv::Mat lab(30, 220, CV_8UC3, kWhite);
  text(lab, "share within (%)", {10, 21}, 0.6);
  cv::rotate(lab, rot, cv::ROTATE_90_COUNTERCLOCKWISE);
  rot.copyTo(img(cv::Rect(8, t + ph / 2 - 110, 30, 220)));
  // Legend at the lower right.
  const int lw = 330, lh = 26 * static_cast<int>(curves.size()) + 34;
  const cv::Point lt(l + pw - lw - 10, t + ph - lh - 10);
  cv::rectangle(img, cv::Rect(lt.x, lt.y, lw, lh), kWhite, cv::FILLED);
  cv::rectangle(img, cv::Rect(lt.x, lt.y, lw, lh), kGridMajor, 1);
  for (size_t i = 0; i < curves.size(); ++i) {
    const cv::Point p(lt.x + 12, lt.y + 20 + 26 * static_cast<int>(i));
    cv::line(img, p, p + cv::Point(30, 0), curves[i].colour, 3, cv::LINE_AA);
    text(img, curves[i].label, p + cv::Point(40, 5), 0.5);
  }
  const cv::Point p(lt.x + 12, lt.y + 20 + 26 * static_cast<int>(curves.size()));
  for (int x = 0; x < 30; x += 6)
    cv::line(img, p + cv::Point(x, 0), p + cv::Point(x + 3, 0), kGridMajor, 1);
  text(img, "paper thresholds", p + cv::Point(40, 5), 0.5);
  write_png(png, img);
}
}  // namespace

std::vector<std::filesystem::path> write_accuracy_curves(const EvalResult& r,
                                                         const std::filesystem::path& dir) {
  const AccuracyCurves curves = accuracy_curves(r);
  const cv::Scalar colours[3] = {bgr(subject_colour(3)), bgr(subject_colour(0)),
                                 bgr(subject_colour(2))};
  const std::vector<double>& d = curves.position_m;
  const std::vector<double>& a = curves.orientation_deg;
  const std::string who = "'" + r.method + "' on " + r.dataset_id + " (" + r.split + ")";
  std::filesystem::create_directories(dir);
  const auto pos_png = dir / "curves_position.png", ori_png = dir / "curves_orientation.png";
  std::vector<Curve> pos, ori;
  for (int k = 0; k < 3; ++k) {
    pos.push_back({AccuracyCurves::kSeries[k], colours[k], curves.position_percent[k]});
    ori.push_back({AccuracyCurves::kSeries[k], colours[k], curves.orientation_percent[k]});
  }
  draw_curves("Position accuracy: " + who, "position error threshold d (m)", 3.0, 0.5, d, pos,
              {0.5, 1.0, 1.5}, pos_png);
  draw_curves("Orientation accuracy: " + who, "orientation error threshold r (deg)", 45.0, 5.0, a,
              ori, {5, 10, 15}, ori_png);
  std::ostringstream csv;
  csv << "kind,threshold,cameras_percent,subjects_id_percent,subjects_match_percent\n";
  auto num = [](double v) { return std::isfinite(v) ? fmt("%.4f", v) : std::string(); };
  for (size_t i = 0; i < d.size(); ++i)
    csv << "position_m," << fmt("%.2f", d[i]) << "," << num(pos[0].y[i]) << "," << num(pos[1].y[i])
        << "," << num(pos[2].y[i]) << "\n";
  for (size_t i = 0; i < a.size(); ++i)
    csv << "orientation_deg," << fmt("%.1f", a[i]) << "," << num(ori[0].y[i]) << ","
        << num(ori[1].y[i]) << "," << num(ori[2].y[i]) << "\n";
  write_file_atomic(dir / "curves.csv", csv.str());
  return {pos_png, ori_png, dir / "curves.csv"};
}

}  // namespace csrd
