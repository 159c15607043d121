// How one annotated person appears to a detector in one view: the quantities a
// detector's recall, left/right confusions and keypoint errors depend on. The simulated
// detector, its calibration against a real detector and the detection statistics all
// read them from here, so the three bucket people the same way.
#pragma once

#include <vector>

#include "core/annotation.h"

namespace csrd {

// Which way a person faces relative to the camera: the angle between the person's
// heading and the ground direction to the camera is < 45 deg (front), > 135 deg (back),
// else side on.
enum class Facing { kFront = 0, kSide = 1, kBack = 2 };
constexpr int kNumFacings = 3;

struct PersonViewContext {
  Box visible_box{};               // bbox_visible, else bbox_full clipped to the image
  double visible_height_px = 0.0;  // height of visible_box
  bool has_visible_fraction = false;
  double visible_fraction = 1.0;  // 1 when the dataset has none (no images)
  // Other annotated people of the view whose visible box covers >= 10 % of this one's.
  int overlapping_people = 0;
  bool truncated = false;  // bbox_full leaves the image
  Facing facing = Facing::kSide;
};

// The visible box a detector sees, in *box: bbox_visible when the dataset has it, else
// bbox_full clipped to the image. False when that box is empty.
bool detector_visible_box(const ViewSubjectAnnotation& person, const PinholeCamera& camera,
                          Box& box);

Facing facing_of(const SubjectAnnotation& subject, const CameraAnnotation& camera);
// The person's heading relative to the ground direction from the person to the camera, in
// (-180, 180] degrees: 0 faces the camera, 180 faces away, positive when the heading lies
// counter-clockwise of that direction seen from above (the right side towards the camera).
// A mirrored image negates it.
double facing_deg(const SubjectAnnotation& subject, const CameraAnnotation& camera);

// One context per view.annotations entry, in that order. A person without a subject
// entry in the frame counts as side on.
std::vector<PersonViewContext> person_view_contexts(const FrameAnnotation& frame,
                                                    const ViewAnnotation& view,
                                                    const CameraAnnotation& camera);

}  // namespace csrd
