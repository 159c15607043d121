#include "eval/ego_truth.h"

#include <algorithm>
#include <set>

#include "core/error.h"

namespace csrd {

const TrueSubject* EgoTruth::find_subject(int id) const {
  for (const auto& s : subjects)
    if (s.id == id) return &s;
  return nullptr;
}

EgoTruth ego_truth(const FrameAnnotation& frame, int reference_view) {
  const CameraAnnotation* ref = frame.find_camera(reference_view);
  if (!ref)
    throw InputError("frame " + std::to_string(frame.frame), "reference_view",
                     "the frame has no camera for view " + std::to_string(reference_view));
  const Pose2 ego = ref->ground_pose();
  EgoTruth t;
  t.frame = frame.frame;
  t.reference_view = reference_view;
  for (const auto& c : frame.cameras)
    if (c.view != reference_view) t.cameras.push_back({c.view, pose_in_ego(ego, c.ground_pose())});
  std::sort(t.cameras.begin(), t.cameras.end(),
            [](const TrueCamera& a, const TrueCamera& b) { return a.view < b.view; });
  std::set<int> visible;
  for (const auto& v : frame.views)
    for (const auto& a : v.annotations) visible.insert(a.id);
  for (const auto& s : frame.subjects)
    t.subjects.push_back(
        {s.id, pose_in_ego(ego, Pose2{s.position, s.yaw_deg}), visible.count(s.id) > 0});
  return t;
}

}  // namespace csrd
