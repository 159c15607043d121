#include "eval/camera_metrics.h"

namespace csrd {

std::vector<CameraError> camera_errors(const EgoTruth& truth, const FramePrediction* prediction) {
  std::vector<CameraError> out;
  out.reserve(truth.cameras.size());
  for (const TrueCamera& c : truth.cameras) {
    CameraError e;
    e.frame = truth.frame;
    e.reference_view = truth.reference_view;
    e.view = c.view;
    e.truth = c.pose;
    const PredictedCamera* p = prediction ? prediction->find_camera(c.view) : nullptr;
    if (p) {
      e.predicted = Pose2{Vec2(p->x, p->y), p->yaw_deg};
      e.error.scored = true;
      e.error.pos = (e.predicted.position - c.pose.position).norm();
      e.error.ori_deg = angle_diff_deg(p->yaw_deg, c.pose.yaw_deg);
    }
    out.push_back(e);
  }
  return out;
}

ErrorStats summarize_cameras(const std::vector<CameraError>& errors) {
  std::vector<PoseError> e;
  e.reserve(errors.size());
  for (const auto& c : errors) e.push_back(c.error);
  return summarize_errors(e);
}

}  // namespace csrd
