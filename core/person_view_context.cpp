#include "core/person_view_context.h"

#include <algorithm>
#include <cmath>

#include "core/geometry.h"

namespace csrd {

namespace {

double area(const Box& b) { return std::max(0.0, b[2] - b[0]) * std::max(0.0, b[3] - b[1]); }

double intersection(const Box& a, const Box& b) {
  return area(
      {std::max(a[0], b[0]), std::max(a[1], b[1]), std::min(a[2], b[2]), std::min(a[3], b[3])});
}

}  // namespace

bool detector_visible_box(const ViewSubjectAnnotation& a, const PinholeCamera& camera, Box& box) {
  const double w = camera.width, h = camera.height;
  box = a.bbox_visible
            ? *a.bbox_visible
            : Box{std::clamp(a.bbox_full[0], 0.0, w), std::clamp(a.bbox_full[1], 0.0, h),
                  std::clamp(a.bbox_full[2], 0.0, w), std::clamp(a.bbox_full[3], 0.0, h)};
  return box[2] > box[0] && box[3] > box[1];
}

Facing facing_of(const SubjectAnnotation& s, const CameraAnnotation& c) {
  const Vec2 to_camera = c.position.head<2>() - s.position;
  if (to_camera.norm() < 1e-9) return Facing::kSide;
  const double cosine = heading_vector(s.yaw_deg).dot(to_camera.normalized());
  if (cosine >= std::cos(deg_to_rad(45.0))) return Facing::kFront;
  if (cosine <= std::cos(deg_to_rad(135.0))) return Facing::kBack;
  return Facing::kSide;
}

double facing_deg(const SubjectAnnotation& s, const CameraAnnotation& c) {
  const Vec2 to_camera = c.position.head<2>() - s.position;
  if (to_camera.norm() < 1e-9) return 0.0;
  return wrap_deg(s.yaw_deg - rad_to_deg(std::atan2(to_camera.y(), to_camera.x())));
}

std::vector<PersonViewContext> person_view_contexts(const FrameAnnotation& frame,
                                                    const ViewAnnotation& view,
                                                    const CameraAnnotation& camera) {
  std::vector<PersonViewContext> out(view.annotations.size());
  for (size_t k = 0; k < out.size(); ++k) {
    const ViewSubjectAnnotation& a = view.annotations[k];
    PersonViewContext& c = out[k];
    detector_visible_box(a, camera.camera, c.visible_box);
    c.visible_height_px = c.visible_box[3] - c.visible_box[1];
    c.has_visible_fraction = a.visible_fraction.has_value();
    c.visible_fraction = a.visible_fraction.value_or(1.0);
    c.truncated = a.truncated;
    const SubjectAnnotation* subject = frame.find_subject(a.id);
    c.facing = subject ? facing_of(*subject, camera) : Facing::kSide;
  }
  for (size_t k = 0; k < out.size(); ++k) {
    const double own = area(out[k].visible_box);
    for (size_t j = 0; j < out.size(); ++j)
      if (own > 0.0 && j != k && intersection(out[k].visible_box, out[j].visible_box) >= 0.1 * own)
        ++out[k].overlapping_people;
  }
  return out;
}

}  // namespace csrd
