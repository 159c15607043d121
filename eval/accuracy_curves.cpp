#include "eval/accuracy_curves.h"

namespace csrd {

AccuracyCurves accuracy_curves(const EvalResult& r) {
  std::vector<PoseError> cams, ids, match;
  for (const auto& f : r.frames) {
    for (const auto& c : f.cameras) cams.push_back(c.error);
    for (const auto& e : f.id.errors) ids.push_back(e.error);
    // Match curve: share of visible true subjects matched within the threshold.
    for (const auto& e : f.match.matched) match.push_back(e.error);
    for (int i = 0; i < f.match.false_negatives(); ++i) match.push_back(PoseError{});
  }
  AccuracyCurves c;
  for (int i = 0; i <= 300; ++i) c.position_m.push_back(0.01 * i);
  for (int i = 0; i <= 450; ++i) c.orientation_deg.push_back(0.1 * i);
  const std::vector<PoseError>* series[3] = {&cams, &ids, &match};
  for (int s = 0; s < 3; ++s) {
    for (double d : c.position_m)
      c.position_percent[s].push_back(share_within_percent(*series[s], d, false));
    for (double a : c.orientation_deg)
      c.orientation_percent[s].push_back(share_within_percent(*series[s], a, true));
  }
  return c;
}

}  // namespace csrd
