// Per-view annotations: projected COCO keypoints with visibility decided by occlusion
// rays through the frame's Embree scene, full boxes from the posed meshes, and whether
// a subject shows in a view at all.
#pragma once

#include <array>
#include <vector>

#include "core/annotation.h"
#include "generator/embree_scene.h"

namespace csrd {

struct PersonJoints {
  int id = 0;
  std::array<Vec3, kNumCocoJoints> joints_world;
  // Depth of each joint under the body surface: a ray that stops this far before the
  // joint and hits nothing has reached the joint's own skin.
  std::array<double, kNumCocoJoints> surface_depth_m;
};

// Rays start this far from the camera centre so the wearer's own face never blocks them.
constexpr double kCameraNearM = 0.05;

// Visibility rays stop this much short of a joint beyond its depth under the skin, so
// points on the surface (nose, eyes, ears) are not decided by float rounding.
constexpr double kSurfaceMarginM = 0.02;
inline double visibility_ray_end_m(double joint_distance_m, double surface_depth_m) {
  return joint_distance_m - surface_depth_m - kSurfaceMarginM;
}

// COCO visibility of a world point for `camera`.
int joint_visibility(const FrameScene& scene, const PinholeCamera& camera, const Vec3& joint_world,
                     double surface_depth_m);

// Which subjects a view lists before (or without) an id buffer.
enum class ListingRule {
  kSampledSurface,  // some sampled vertex of the posed mesh is visible (no images)
  kAllInView,       // every subject whose box meets the image; the id buffer decides later
};

// `people[k]` describes scene.people()[k]. With kAllInView, the renderer's id buffer
// (apply_id_buffer) then keeps exactly the subjects with at least one pixel.
ViewAnnotation annotate_view(const FrameScene& scene, const CameraAnnotation& camera,
                             const std::vector<PersonJoints>& people, ListingRule rule);
TopViewAnnotation annotate_top_view(const FrameScene& scene, const PinholeCamera& top_camera);

// Box of a world-frame mesh's vertices in front of the camera; false if none is.
bool projected_box(const TriangleMesh& mesh_world, const PinholeCamera& camera, Box& box);

}  // namespace csrd
