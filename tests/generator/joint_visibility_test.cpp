// COCO visibility flags as an annotator would set them, checked on rendered csrd2 frames:
// what front-, back- and side-facing people show, and agreement with an independent
// reading of the rendered id and depth buffers.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "core/annotation.h"
#include "core/dataset_manifest.h"
#include "core/geometry.h"
#include "generator/dataset_writer.h"
#include "generator/image_io.h"
#include "small_dataset.h"

namespace csrd {
namespace {

namespace fs = std::filesystem;

constexpr int kWidth = 512, kHeight = 384;

// 30 test frames of csrd2 at half resolution, generated once for every test process.
const fs::path& rendered_frames() {
  static const fs::path path = [] {
    ConfigRequest r;
    r.preset = "csrd2";
    r.set = {"image.width=512", "image.height=384", "image.samples_per_pixel=1"};
    GenerateOptions o;
    o.images = true;
    o.frame_range = std::make_pair(1000, 1030);
    return testing::generated_once(resolve_config(r), o, "csrd_visibility_tests_");
  }();
  return path;
}

std::vector<FrameAnnotation> frames() {
  std::vector<FrameAnnotation> out;
  const DatasetManifest m = read_dataset_manifest(rendered_frames());
  for (const auto& f : m.frames)
    out.push_back(read_frame_annotation(frame_annotation_path(rendered_frames(), f.frame)));
  return out;
}

enum class Facing { kFront, kBack, kSide };

// Where the camera stands seen from the person: the bearing of the camera relative to
// the person's facing (positive: on the person's left).
double camera_bearing_deg(const SubjectAnnotation& s, const CameraAnnotation& c) {
  const Vec2 to_cam = c.position.head<2>() - s.position;
  return wrap_deg(rad_to_deg(std::atan2(to_cam.y(), to_cam.x())) - s.yaw_deg);
}

Facing facing_of(double bearing_deg) {
  if (std::abs(bearing_deg) < 45) return Facing::kFront;
  if (std::abs(bearing_deg) > 135) return Facing::kBack;
  return Facing::kSide;
}

struct Share {
  int hit = 0, of = 0;
  double value() const { return of ? static_cast<double>(hit) / of : 0.0; }
};

TEST(JointVisibility, UnoccludedPeopleShowWhatFacesTheCamera) {
  Share front_back_shoulders_hips, side_near_shoulder, side_far_shoulder;
  int front_back_people = 0, side_people = 0;
  for (const FrameAnnotation& f : frames())
    for (const ViewAnnotation& v : f.views) {
      const CameraAnnotation* cam = f.find_camera(v.view);
      for (const ViewSubjectAnnotation& a : v.annotations) {
        if (!a.visible_fraction || *a.visible_fraction < 0.9 || a.truncated) continue;
        const SubjectAnnotation* s = f.find_subject(a.id);
        const double distance = (cam->position.head<2>() - s->position).norm();
        if (distance < 5 || distance > 15) continue;
        const double bearing = camera_bearing_deg(*s, *cam);
        if (facing_of(bearing) != Facing::kSide) {
          ++front_back_people;
          for (int j : {kLeftShoulder, kRightShoulder, kLeftHip, kRightHip}) {
            if (a.keypoints[j].vis == kOutsideImage) continue;
            ++front_back_shoulders_hips.of;
            front_back_shoulders_hips.hit += a.keypoints[j].vis == kVisible;
          }
        } else {
          ++side_people;
          const int near = bearing > 0 ? kLeftShoulder : kRightShoulder;
          const int far = bearing > 0 ? kRightShoulder : kLeftShoulder;
          if (a.keypoints[near].vis != kOutsideImage) {
            ++side_near_shoulder.of;
            side_near_shoulder.hit += a.keypoints[near].vis == kVisible;
          }
          if (a.keypoints[far].vis != kOutsideImage) {
            ++side_far_shoulder.of;
            side_far_shoulder.hit += a.keypoints[far].vis == kOccluded;
          }
        }
      }
    }
  std::printf(
      "[info] front/back people %d: shoulders and hips visible %.1f%% of %d; side people %d: "
      "near shoulder visible %.1f%%, far shoulder occluded %.1f%%\n",
      front_back_people, 100 * front_back_shoulders_hips.value(), front_back_shoulders_hips.of,
      side_people, 100 * side_near_shoulder.value(), 100 * side_far_shoulder.value());
  ASSERT_GT(front_back_people, 30);
  ASSERT_GT(side_people, 30);
  EXPECT_GE(front_back_shoulders_hips.value(), 0.90);
  EXPECT_GE(side_near_shoulder.value(), 0.90);
  EXPECT_GT(side_far_shoulder.value(), 0.5);
}

// An independent reading of the rendered buffers: a joint is visible when its pixel shows
// the person and the person's nearest surface there lies at most a body's depth in front
// of the joint (0.20 m; face points lie on the skin: 0.06 m, and may sit on the outline).
// It shares nothing with the flags but the joint positions. The buffers cannot tell which
// part of a body covers a joint (a leg crossing in front of the other knee, a hand in
// front of the hip): those joints, occluded by the flags and "visible" to this reading,
// are most of the 6 % on which the two differ.
TEST(JointVisibility, FlagsAgreeWithTheRenderedIdAndDepthBuffers) {
  Share own_id_near_visible, agreement;
  int listed = 0;
  for (const FrameAnnotation& f : frames())
    for (const ViewAnnotation& v : f.views) {
      const std::string folder = "view" + std::to_string(v.view);
      std::vector<uint16_t> ids;
      std::vector<float> depth;
      read_ids_png(rendered_frames() / "ids" / folder / (frame_stem(f.frame) + ".png"), ids);
      read_depth_exr(rendered_frames() / "depth" / folder / (frame_stem(f.frame) + ".exr"), depth);
      const CameraAnnotation* cam = f.find_camera(v.view);
      for (const ViewSubjectAnnotation& a : v.annotations) {
        const SubjectAnnotation* s = f.find_subject(a.id);
        for (int j = 0; j < kNumCocoJoints; ++j) {
          const Keypoint& kp = a.keypoints[j];
          if (kp.vis == kOutsideImage) continue;
          const int px = static_cast<int>(kp.u), py = static_cast<int>(kp.v);
          ASSERT_TRUE(px >= 0 && py >= 0 && px < kWidth && py < kHeight);
          bool own_near = false;
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              const int x = px + dx, y = py + dy;
              if (x >= 0 && y >= 0 && x < kWidth && y < kHeight && ids[y * kWidth + x] == a.id)
                own_near = true;
            }
          if (kp.vis == kVisible) {
            ++own_id_near_visible.of;
            own_id_near_visible.hit += own_near;
          }
          const size_t pix = static_cast<size_t>(py) * kWidth + px;
          const double range = (s->joints_world[j] - cam->position).norm();
          // The person's nearest surface around the joint's pixel (3x3: a face point on
          // the outline may fall just outside the head's pixels).
          double nearest = std::numeric_limits<double>::infinity();
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              const int x = px + dx, y = py + dy;
              if (x >= 0 && y >= 0 && x < kWidth && y < kHeight && ids[y * kWidth + x] == a.id)
                nearest = std::min(nearest, static_cast<double>(depth[y * kWidth + x]));
            }
          const double body_depth_m = j <= kRightEar ? 0.06 : 0.20;
          const bool buffers_visible = nearest >= range - body_depth_m && nearest <= range + 0.05 &&
                                       (j <= kRightEar || ids[pix] == a.id);
          ++agreement.of;
          if (buffers_visible == (kp.vis == kVisible)) {
            ++agreement.hit;
          } else if (++listed <= 15) {
            std::printf(
                "disagree: frame %d view %d id %d %s: flag %d, pixel id %d, depth %.2f, "
                "range %.2f\n",
                f.frame, v.view, a.id, std::string(coco_joint_names()[j]).c_str(), kp.vis, ids[pix],
                depth[pix], range);
          }
        }
      }
    }
  std::printf(
      "[info] %d visible joints: %.1f%% with their person's id in the 3x3 pixels; flags and "
      "buffers agree on %.1f%% of %d in-image joints\n",
      own_id_near_visible.of, 100 * own_id_near_visible.value(), 100 * agreement.value(),
      agreement.of);
  ASSERT_GT(agreement.of, 3000);
  EXPECT_GE(own_id_near_visible.value(), 0.98);
  EXPECT_GE(agreement.value(), 0.92);
}

}  // namespace
}  // namespace csrd
