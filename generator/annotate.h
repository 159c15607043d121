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
  // What shows each joint to a camera (PosedHuman): the skin of these joints ...
  const std::array<std::vector<int>, kNumCocoJoints>* covering_joints = nullptr;
  // ... no deeper in front of it than this,
  std::array<double, kNumCocoJoints> local_radius_m{};
  // and which joint each triangle of the person's mesh belongs to.
  const std::vector<uint16_t>* triangle_joint = nullptr;
};

// Rays start this far from the camera centre so the wearer's own face never blocks them.
constexpr double kCameraNearM = 0.05;

// COCO visibility of joint j of `person` (scene.people()[k] has the person's id) for
// `camera`, as an annotator marks it: outside the image, visible (2) when the first
// surface on the camera ray to the joint is the person's own skin at that joint (a
// triangle of one of the joint's covering joints, no deeper in front of the joint than
// its local radius, or no surface at all), occluded (1) when anything else comes first:
// another person, a prop, a building, or another part of the same body.
int joint_visibility(const FrameScene& scene, const PinholeCamera& camera,
                     const PersonJoints& person, int joint);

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
