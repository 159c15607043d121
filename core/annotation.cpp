#include "core/annotation.h"

#include <cmath>

namespace csrd {

namespace {
// Quanta of the numbers written: sub-micrometre positions keep re-projection errors far
// below 0.01 px; angles to 1e-6 degrees.
constexpr double kMeters = 1e-7;
constexpr double kPixels = 1e-5;
constexpr double kDegrees = 1e-6;
constexpr double kUnitless = 1e-12;

Json vec_json(const Eigen::VectorXd& v, double q) {
  Json a = Json::array();
  for (int i = 0; i < v.size(); ++i) a.push_back(round_to(v[i], q));
  return a;
}

Json box_json(const Box& b) {
  return Json::array({round_to(b[0], kPixels), round_to(b[1], kPixels), round_to(b[2], kPixels),
                      round_to(b[3], kPixels)});
}

Box box_from(const JsonView& v) {
  v.expect_array(4);
  Box b;
  for (size_t i = 0; i < 4; ++i) b[i] = v.at(i).as_number();
  if (b[2] < b[0] || b[3] < b[1]) v.fail("box must satisfy x1 <= x2 and y1 <= y2");
  return b;
}

Eigen::VectorXd vec_from(const JsonView& v, int n) {
  v.expect_array(n);
  Eigen::VectorXd out(n);
  for (int i = 0; i < n; ++i) out[i] = v.at(i).as_number();
  return out;
}

Json camera_json(const PinholeCamera& c) {
  Json j;
  j["width"] = c.width;
  j["height"] = c.height;
  j["K"] = matrix_to_json(c.K, kUnitless);
  j["cam_from_world"] = matrix_to_json(c.cam_from_world.matrix(), kUnitless);
  return j;
}

PinholeCamera camera_from(const JsonView& v) {
  PinholeCamera c;
  c.width = v.at("width").as_int();
  c.height = v.at("height").as_int();
  if (c.width <= 0 || c.height <= 0) v.at("width").fail("image size must be positive");
  c.K = matrix_from_json(v.at("K"), 3, 3);
  if (!(c.K(0, 0) > 0.0 && c.K(1, 1) > 0.0) || c.K(2, 0) != 0.0 || c.K(2, 1) != 0.0 ||
      c.K(2, 2) != 1.0)
    v.at("K").fail("expected a pinhole matrix [[fx, s, cx], [0, fy, cy], [0, 0, 1]], fx, fy > 0");
  const Eigen::Matrix4d m = matrix_from_json(v.at("cam_from_world"), 4, 4);
  if (m(3, 0) != 0.0 || m(3, 1) != 0.0 || m(3, 2) != 0.0 || m(3, 3) != 1.0)
    v.at("cam_from_world").fail("the last row of a rigid transform is [0, 0, 0, 1]");
  c.cam_from_world.matrix() = m;
  const Mat3 r = m.topLeftCorner<3, 3>();
  if ((r * r.transpose() - Mat3::Identity()).norm() > 1e-6)
    v.at("cam_from_world").fail("rotation part is not orthonormal");
  return c;
}
}  // namespace

Json matrix_to_json(const Eigen::MatrixXd& m, double quantum) {
  Json rows = Json::array();
  for (int r = 0; r < m.rows(); ++r) {
    Json row = Json::array();
    for (int c = 0; c < m.cols(); ++c) row.push_back(round_to(m(r, c), quantum));
    rows.push_back(row);
  }
  return rows;
}

Eigen::MatrixXd matrix_from_json(const JsonView& v, int rows, int cols) {
  v.expect_array(rows);
  Eigen::MatrixXd m(rows, cols);
  for (int r = 0; r < rows; ++r) {
    const JsonView row = v.at(r);
    row.expect_array(cols);
    for (int c = 0; c < cols; ++c) m(r, c) = row.at(c).as_number();
  }
  return m;
}

const SubjectAnnotation* FrameAnnotation::find_subject(int id) const {
  for (const auto& s : subjects)
    if (s.id == id) return &s;
  return nullptr;
}

const CameraAnnotation* FrameAnnotation::find_camera(int view) const {
  for (const auto& c : cameras)
    if (c.view == view) return &c;
  return nullptr;
}

Json to_json(const FrameAnnotation& f) {
  Json j;
  j["frame"] = f.frame;
  j["split"] = f.split;
  j["environment"] = {{"sun_azimuth_deg", round_to(f.environment.sun_azimuth_deg, kDegrees)},
                      {"sun_elevation_deg", round_to(f.environment.sun_elevation_deg, kDegrees)},
                      {"layout_seed", f.environment.layout_seed},
                      {"layout_index", f.environment.layout_index}};
  Json cams = Json::array();
  for (const auto& c : f.cameras) {
    Json cj;
    cj["view"] = c.view;
    cj["wearer_id"] = c.wearer_id;
    const Json camera = camera_json(c.camera);
    for (auto& [k, v] : camera.items()) cj[k] = v;
    cj["position"] = vec_json(c.position, kMeters);
    cj["yaw_deg"] = round_to(c.yaw_deg, kDegrees);
    cj["pitch_deg"] = round_to(c.pitch_deg, kDegrees);
    cj["roll_deg"] = round_to(c.roll_deg, kDegrees);
    cams.push_back(cj);
  }
  j["cameras"] = cams;
  Json subs = Json::array();
  for (const auto& s : f.subjects) {
    Json sj;
    sj["id"] = s.id;
    sj["identity"] = s.identity;
    sj["position"] = vec_json(s.position, kMeters);
    sj["yaw_deg"] = round_to(s.yaw_deg, kDegrees);
    sj["height_m"] = round_to(s.height_m, kMeters);
    sj["is_camera_wearer"] = s.is_camera_wearer;
    sj["walking"] = s.walking;
    sj["gait_phase"] = round_to(s.gait_phase, 1e-9);
    Json joints = Json::array();
    for (const auto& p : s.joints_world) joints.push_back(vec_json(p, kMeters));
    sj["joints_world"] = joints;
    subs.push_back(sj);
  }
  j["subjects"] = subs;
  Json views = Json::array();
  for (const auto& v : f.views) {
    Json anns = Json::array();
    for (const auto& a : v.annotations) {
      Json aj;
      aj["id"] = a.id;
      aj["bbox_full"] = box_json(a.bbox_full);
      aj["bbox_visible"] = a.bbox_visible ? box_json(*a.bbox_visible) : Json(nullptr);
      aj["visible_fraction"] =
          a.visible_fraction ? Json(round_to(*a.visible_fraction, 1e-6)) : Json(nullptr);
      aj["truncated"] = a.truncated;
      Json kps = Json::array();
      for (const auto& k : a.keypoints)
        kps.push_back(Json::array({round_to(k.u, kPixels), round_to(k.v, kPixels), k.vis}));
      aj["keypoints"] = kps;
      anns.push_back(aj);
    }
    views.push_back({{"view", v.view}, {"annotations", anns}});
  }
  j["views"] = views;
  Json top_anns = Json::array();
  for (const auto& t : f.top.annotations)
    top_anns.push_back({{"id", t.id}, {"bbox", box_json(t.bbox)}});
  Json top = camera_json(f.top.camera);
  top["annotations"] = top_anns;
  j["top"] = top;
  return j;
}

FrameAnnotation frame_annotation_from_json(const Json& json, const std::string& file) {
  const JsonView root(json, file);
  root.expect_object();
  FrameAnnotation f;
  f.frame = root.at("frame").as_int();
  if (f.frame < 0) root.at("frame").fail("frame numbers are non-negative");
  f.split = root.at("split").as_string();
  if (f.split != "train" && f.split != "test") root.at("split").fail("expected train or test");
  const JsonView env = root.at("environment");
  f.environment.sun_azimuth_deg = env.at("sun_azimuth_deg").as_number();
  f.environment.sun_elevation_deg = env.at("sun_elevation_deg").as_number();
  if (env.has("layout_seed")) {
    const JsonView seed = env.at("layout_seed");
    if (!seed.json().is_number_unsigned()) seed.fail("expected a non-negative integer");
    f.environment.layout_seed = seed.json().get<uint64_t>();
  }
  if (env.has("layout_index")) f.environment.layout_index = env.at("layout_index").as_int();

  const JsonView cams = root.at("cameras");
  for (size_t i = 0; i < cams.size(); ++i) {
    const JsonView c = cams.at(i);
    CameraAnnotation ca;
    ca.view = c.at("view").as_int();
    if (ca.view < 1) c.at("view").fail("views are numbered from 1");
    if (f.find_camera(ca.view))
      c.at("view").fail("camera view " + std::to_string(ca.view) + " listed twice");
    ca.wearer_id = c.at("wearer_id").as_int();
    ca.camera = camera_from(c);
    ca.position = vec_from(c.at("position"), 3);
    ca.yaw_deg = c.at("yaw_deg").as_number();
    ca.pitch_deg = c.at("pitch_deg").as_number();
    ca.roll_deg = c.at("roll_deg").as_number();
    f.cameras.push_back(ca);
  }
  const JsonView subs = root.at("subjects");
  for (size_t i = 0; i < subs.size(); ++i) {
    const JsonView s = subs.at(i);
    SubjectAnnotation sa;
    sa.id = s.at("id").as_int();
    if (sa.id <= 0) s.at("id").fail("subject ids are positive integers");
    if (f.find_subject(sa.id)) s.at("id").fail("duplicate subject id " + std::to_string(sa.id));
    sa.identity = s.at("identity").as_int();
    sa.position = vec_from(s.at("position"), 2);
    sa.yaw_deg = s.at("yaw_deg").as_number();
    sa.height_m = s.at("height_m").as_number();
    sa.is_camera_wearer = s.at("is_camera_wearer").as_bool();
    if (s.has("walking")) sa.walking = s.at("walking").as_bool();
    if (s.has("gait_phase")) sa.gait_phase = s.at("gait_phase").as_number();
    const JsonView joints = s.at("joints_world");
    joints.expect_array(kNumCocoJoints);
    for (int k = 0; k < kNumCocoJoints; ++k) sa.joints_world[k] = vec_from(joints.at(k), 3);
    f.subjects.push_back(sa);
  }
  const JsonView views = root.at("views");
  for (size_t i = 0; i < views.size(); ++i) {
    const JsonView v = views.at(i);
    ViewAnnotation va;
    va.view = v.at("view").as_int();
    if (!f.find_camera(va.view))
      v.at("view").fail("no camera with view " + std::to_string(va.view) + " in /cameras");
    for (const auto& other : f.views)
      if (other.view == va.view)
        v.at("view").fail("view " + std::to_string(va.view) + " listed twice");
    const JsonView anns = v.at("annotations");
    for (size_t a = 0; a < anns.size(); ++a) {
      const JsonView aj = anns.at(a);
      ViewSubjectAnnotation an;
      an.id = aj.at("id").as_int();
      if (!f.find_subject(an.id)) aj.at("id").fail("no subject with this id in the frame");
      an.bbox_full = box_from(aj.at("bbox_full"));
      if (aj.has("bbox_visible") && !aj.at("bbox_visible").json().is_null())
        an.bbox_visible = box_from(aj.at("bbox_visible"));
      if (aj.has("visible_fraction") && !aj.at("visible_fraction").json().is_null())
        an.visible_fraction = aj.at("visible_fraction").as_number();
      an.truncated = aj.at("truncated").as_bool();
      const JsonView kps = aj.at("keypoints");
      kps.expect_array(kNumCocoJoints);
      for (int k = 0; k < kNumCocoJoints; ++k) {
        const JsonView kp = kps.at(k);
        kp.expect_array(3);
        an.keypoints[k].u = kp.at(0).as_number();
        an.keypoints[k].v = kp.at(1).as_number();
        an.keypoints[k].vis = kp.at(2).as_int();
        if (an.keypoints[k].vis < 0 || an.keypoints[k].vis > 2)
          kp.at(2).fail("visibility must be 0, 1 or 2");
      }
      va.annotations.push_back(an);
    }
    f.views.push_back(va);
  }
  const JsonView top = root.at("top");
  f.top.camera = camera_from(top);
  const JsonView tops = top.at("annotations");
  for (size_t i = 0; i < tops.size(); ++i) {
    TopBox tb;
    tb.id = tops.at(i).at("id").as_int();
    if (!f.find_subject(tb.id)) tops.at(i).at("id").fail("no subject with this id in the frame");
    tb.bbox = box_from(tops.at(i).at("bbox"));
    f.top.annotations.push_back(tb);
  }
  return f;
}

FrameAnnotation read_frame_annotation(const std::filesystem::path& path) {
  return frame_annotation_from_json(read_json_file(path), path.string());
}

}  // namespace csrd
