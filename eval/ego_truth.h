// Ground truth of one frame seen from its reference view (eval/README.md): every camera
// and subject expressed in the reference camera's ego BEV frame (x forward, y left).
#pragma once

#include <vector>

#include "core/annotation.h"
#include "core/geometry.h"

namespace csrd {

struct TrueCamera {
  int view = 0;
  Pose2 pose;  // in the reference view's ego frame
};

struct TrueSubject {
  int id = 0;
  Pose2 pose;            // in the reference view's ego frame
  bool visible = false;  // listed in at least one view's annotations
};

struct EgoTruth {
  int frame = 0;
  int reference_view = 1;
  std::vector<TrueCamera> cameras;  // the non-reference views, by view number
  std::vector<TrueSubject> subjects;
  const TrueSubject* find_subject(int id) const;
};

// Throws InputError when the frame has no camera `reference_view`.
EgoTruth ego_truth(const FrameAnnotation& frame, int reference_view);

}  // namespace csrd
