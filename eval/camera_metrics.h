// Metric I, camera registration (eval/README.md): per (frame, non-reference view) the
// position error (m) and wrapped yaw error (deg); a camera not output is a miss.
#pragma once

#include <vector>

#include "core/predictions.h"
#include "eval/ego_truth.h"
#include "eval/error_stats.h"

namespace csrd {

struct CameraError {
  int frame = 0;
  int reference_view = 1;
  int view = 0;
  PoseError error;  // scored = false when the method did not output this camera
  Pose2 truth;      // in the reference view's ego frame
  Pose2 predicted;  // meaningful when scored
};

// One entry per non-reference camera of the truth; `prediction` may be null (a frame
// the method did not output: every camera is a miss).
std::vector<CameraError> camera_errors(const EgoTruth& truth, const FramePrediction* prediction);

ErrorStats summarize_cameras(const std::vector<CameraError>& errors);

}  // namespace csrd
