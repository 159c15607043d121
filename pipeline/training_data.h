// Training targets from the ground truth (csrd train). A detection with a sidecar id
// becomes one LocoNet sample: its encoded keypoints, and the subject's position and yaw in
// the detection's camera ego BEV frame.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/annotation.h"
#include "core/dataset_manifest.h"
#include "core/detections.h"
#include "core/geometry.h"
#include "core/split.h"
#include "pipeline/loconet.h"

namespace csrd {

// The subject's annotated ground position and face yaw in a camera's ego BEV frame (`ego` =
// CameraAnnotation::ground_pose()): LocoNet's target, and oracle-vtm's point.
BevPoint subject_in_ego(const Pose2& ego, const SubjectAnnotation& subject);

struct TrainingSample {
  int frame = 0, view = 0, index = 0, subject_id = 0;
  LocoNetSample sample;
};

// Frames of `split` that the detections cover; keypoints encoded as `input` says.
std::vector<TrainingSample> loconet_training_samples(const std::filesystem::path& root,
                                                     const DatasetManifest& manifest,
                                                     const DetectionSet& detections,
                                                     const DetectionIdSet& ids, const Split& split,
                                                     KeypointInput input);

}  // namespace csrd
