// Choosing the registration thresholds on the train split (csrd tune): the only other
// place besides LocoNet training where the id sidecar is read. The association F1 here
// is the metric's own implementation (core/association_scoring.h, mean over frames) as
// fractions, computed from the sidecar.
#pragma once

#include <vector>

#include "core/detections.h"
#include "core/predictions.h"

namespace csrd {

struct AssociationScore {
  double precision = 0, recall = 0, f1 = 0;  // means over scored frames, in [0, 1]
  int frames = 0;
};
AssociationScore association_score(const Predictions& predictions, const DetectionIdSet& ids);

}  // namespace csrd
