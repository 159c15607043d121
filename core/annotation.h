// The per-frame annotation of a csrd dataset (frames/<frame>.json), as documented in
// docs/dataset_format.md. Field names are a contract shared with every exporter,
// detector model and the metrics.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/coco.h"
#include "core/json_io.h"

namespace csrd {

using Box = std::array<double, 4>;  // x1, y1, x2, y2 in pixels

struct Environment {
  double sun_azimuth_deg = 0.0;  // heading of the direction towards the sun
  double sun_elevation_deg = 45.0;
  uint64_t layout_seed = 0;  // the city layout the frame stands in
  int layout_index = 0;
};

struct CameraAnnotation {
  int view = 1;
  int wearer_id = 0;
  PinholeCamera camera;
  Vec3 position = Vec3::Zero();  // optical centre in world
  double yaw_deg = 0.0, pitch_deg = 0.0, roll_deg = 0.0;

  Pose2 ground_pose() const { return Pose2{position.head<2>(), yaw_deg}; }
};

struct SubjectAnnotation {
  int id = 0;
  int identity = 0;
  Vec2 position = Vec2::Zero();  // ground point
  double yaw_deg = 0.0;          // torso / face heading
  double height_m = 1.7;
  bool is_camera_wearer = false;
  bool walking = false;
  double gait_phase = 0.0;  // [0, 1), meaningful when walking
  std::array<Vec3, kNumCocoJoints> joints_world;
};

struct Keypoint {
  double u = 0.0, v = 0.0;
  int vis = kOutsideImage;
};

struct ViewSubjectAnnotation {
  int id = 0;
  Box bbox_full{};
  std::optional<Box> bbox_visible;         // from the id buffer; absent without images
  std::optional<double> visible_fraction;  // visible pixels / unoccluded pixels
  bool truncated = false;                  // bbox_full leaves the image
  std::array<Keypoint, kNumCocoJoints> keypoints;
};

struct ViewAnnotation {
  int view = 1;
  std::vector<ViewSubjectAnnotation> annotations;
};

struct TopBox {
  int id = 0;
  Box bbox{};
};

struct TopViewAnnotation {
  PinholeCamera camera;  // straight down, image x = world +x, image up = world +y
  std::vector<TopBox> annotations;
};

struct FrameAnnotation {
  int frame = 0;
  std::string split = "test";
  Environment environment;
  std::vector<CameraAnnotation> cameras;
  std::vector<SubjectAnnotation> subjects;
  std::vector<ViewAnnotation> views;
  TopViewAnnotation top;

  const SubjectAnnotation* find_subject(int id) const;
  const CameraAnnotation* find_camera(int view) const;
};

Json to_json(const FrameAnnotation& frame);
// Validates while reading; errors name `file` and the JSON path.
FrameAnnotation frame_annotation_from_json(const Json& json, const std::string& file);
FrameAnnotation read_frame_annotation(const std::filesystem::path& path);

// Matrix helpers shared by annotation-like formats.
Json matrix_to_json(const Eigen::MatrixXd& m, double quantum);
Eigen::MatrixXd matrix_from_json(const JsonView& view, int rows, int cols);

}  // namespace csrd
