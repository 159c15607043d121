#include "generator/annotate.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace csrd {

int joint_visibility(const FrameScene& scene, const PinholeCamera& camera,
                     const PersonJoints& person, int j) {
  const Vec3& joint = person.joints_world[j];
  const Vec3 uvz = camera.project(joint);
  if (uvz.z() <= kCameraNearM || !camera.in_image(uvz.x(), uvz.y())) return kOutsideImage;
  const Vec3 origin = camera.position_in_world();
  const Vec3 to_joint = joint - origin;
  const double distance = to_joint.norm();
  const SceneHit hit = scene.intersect(origin, to_joint / distance, kCameraNearM, distance);
  if (!hit.hit) return kVisible;
  if (hit.subject_id != person.id) return kOccluded;
  CSRD_CHECK(person.triangle_joint && hit.prim_id < person.triangle_joint->size(),
             "a person's triangle without its joint");
  const std::vector<int>& cover = (*person.covering_joints)[j];
  const int part = (*person.triangle_joint)[hit.prim_id];
  const bool own_part = std::binary_search(cover.begin(), cover.end(), part);
  return own_part && distance - hit.t <= person.local_radius_m[j] ? kVisible : kOccluded;
}

bool projected_box(const TriangleMesh& mesh, const PinholeCamera& camera, Box& box) {
  double x1 = std::numeric_limits<double>::infinity(), y1 = x1, x2 = -x1, y2 = -x1;
  bool any = false;
  for (const auto& p : mesh.positions) {
    const Vec3 uvz = camera.project(p.cast<double>());
    if (uvz.z() <= kCameraNearM) continue;
    any = true;
    x1 = std::min(x1, uvz.x());
    y1 = std::min(y1, uvz.y());
    x2 = std::max(x2, uvz.x());
    y2 = std::max(y2, uvz.y());
  }
  if (any) box = {x1, y1, x2, y2};
  return any;
}

namespace {

bool box_meets_image(const Box& b, const PinholeCamera& c) {
  return b[2] > 0 && b[3] > 0 && b[0] < c.width && b[1] < c.height;
}

// Is some surface point of the person visible? Samples up to ~600 vertices.
bool surface_visible(const FrameScene& scene, const PinholeCamera& camera,
                     const TriangleMesh& mesh) {
  const Vec3 origin = camera.position_in_world();
  const size_t step = std::max<size_t>(1, mesh.positions.size() / 600);
  for (size_t i = 0; i < mesh.positions.size(); i += step) {
    const Vec3 p = mesh.positions[i].cast<double>();
    const Vec3 uvz = camera.project(p);
    if (uvz.z() <= kCameraNearM || !camera.in_image(uvz.x(), uvz.y())) continue;
    const Vec3 d = p - origin;
    const double dist = d.norm();
    if (!scene.occluded(origin, d / dist, kCameraNearM, dist - 0.01)) return true;
  }
  return false;
}

}  // namespace

ViewAnnotation annotate_view(const FrameScene& scene, const CameraAnnotation& cam,
                             const std::vector<PersonJoints>& people, ListingRule rule) {
  ViewAnnotation view;
  view.view = cam.view;
  const PinholeCamera& camera = cam.camera;
  for (size_t k = 0; k < people.size(); ++k) {
    const PersonGeometry& geom = scene.people()[k];
    if (geom.subject_id == cam.wearer_id) continue;  // a head camera does not see its wearer
    Box full;
    if (!projected_box(geom.mesh, camera, full) || !box_meets_image(full, camera)) continue;
    if (rule == ListingRule::kSampledSurface && !surface_visible(scene, camera, geom.mesh))
      continue;
    ViewSubjectAnnotation a;
    a.id = geom.subject_id;
    a.bbox_full = full;
    a.truncated = full[0] < 0 || full[1] < 0 || full[2] > camera.width || full[3] > camera.height;
    for (int j = 0; j < kNumCocoJoints; ++j) {
      const Vec3& joint = people[k].joints_world[j];
      const Vec3 uvz = camera.project(joint);
      Keypoint& kp = a.keypoints[j];
      kp.vis = joint_visibility(scene, camera, people[k], j);
      if (uvz.z() > kCameraNearM) {
        kp.u = uvz.x();
        kp.v = uvz.y();
      }
    }
    view.annotations.push_back(a);
  }
  return view;
}

TopViewAnnotation annotate_top_view(const FrameScene& scene, const PinholeCamera& top_camera) {
  TopViewAnnotation top;
  top.camera = top_camera;
  for (const auto& geom : scene.people()) {
    Box b;
    if (!projected_box(geom.mesh, top_camera, b) || !box_meets_image(b, top_camera)) continue;
    top.annotations.push_back({geom.subject_id, b});
  }
  return top;
}

}  // namespace csrd
