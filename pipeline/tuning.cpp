#include "pipeline/tuning.h"

#include "core/association_scoring.h"

namespace csrd {

AssociationScore association_score(const Predictions& predictions, const DetectionIdSet& ids) {
  std::vector<AssociationFrame> frames;
  for (const FramePrediction& fp : predictions.frames)
    if (const FrameDetectionIds* fi = ids.find_frame(fp.frame))
      frames.push_back(score_association(fp.frame, &fp, *fi));
  const AssociationSummary s = summarize_association(frames, kFraction);
  AssociationScore out;
  out.frames = s.frames_scored;
  if (s.frames_scored) {
    out.precision = s.frame_mean.precision;
    out.recall = s.frame_mean.recall;
    out.f1 = s.frame_mean.f1;
  }
  return out;
}

}  // namespace csrd
