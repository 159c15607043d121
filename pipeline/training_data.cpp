#include "pipeline/training_data.h"

#include "core/annotation.h"
#include "core/error.h"
#include "core/geometry.h"

namespace csrd {

BevPoint subject_in_ego(const Pose2& ego, const SubjectAnnotation& subject) {
  const Vec2 p = point_in_ego(ego, subject.position);
  return {p.x(), p.y(), yaw_in_ego_deg(ego, subject.yaw_deg)};
}

std::vector<TrainingSample> loconet_training_samples(const std::filesystem::path& root,
                                                     const DatasetManifest& manifest,
                                                     const DetectionSet& detections,
                                                     const DetectionIdSet& ids, const Split& split,
                                                     KeypointInput input) {
  std::vector<TrainingSample> out;
  for (const ManifestFrame& mf : manifest.frames) {
    if (!split.contains(mf.split)) continue;
    const FrameDetections* fd = detections.find_frame(mf.frame);
    if (!fd) continue;
    const FrameDetectionIds* fi = ids.find_frame(mf.frame);
    if (!fi) continue;
    const FrameAnnotation ann = read_frame_annotation(frame_annotation_path(root, mf.frame));
    for (const ViewDetections& vd : fd->views) {
      const CameraAnnotation* cam = ann.find_camera(vd.view);
      if (!cam) continue;
      const AssumedPinhole pinhole =
          AssumedPinhole::for_image(cam->camera.width, cam->camera.height);
      const Pose2 ego = cam->ground_pose();
      for (size_t i = 0; i < vd.detections.size(); ++i) {
        const int id = fi->id_of(vd.view, static_cast<int>(i));
        const SubjectAnnotation* s = id ? ann.find_subject(id) : nullptr;
        if (!s) continue;
        TrainingSample t;
        t.frame = mf.frame;
        t.view = vd.view;
        t.index = static_cast<int>(i);
        t.subject_id = id;
        t.sample.input = encode_keypoints(vd.detections[i], pinhole, input);
        t.sample.target = subject_in_ego(ego, *s);
        out.push_back(std::move(t));
      }
    }
  }
  return out;
}

}  // namespace csrd
