#include "pipeline/tuning.h"

#include <map>

namespace csrd {

AssociationScore association_score(const Predictions& predictions, const DetectionIdSet& ids) {
  AssociationScore out;
  double sp = 0, sr = 0, sf = 0;
  for (const FramePrediction& fp : predictions.frames) {
    const FrameDetectionIds* fi = ids.find_frame(fp.frame);
    if (!fi) continue;
    std::map<DetectionRef, int> subject_of;
    for (size_t s = 0; s < fp.subjects.size(); ++s)
      for (const auto& d : fp.subjects[s].detections) subject_of[d] = static_cast<int>(s);
    long tp = 0, fpos = 0, fn = 0;
    for (const auto& [va, ia] : fi->ids_by_view)
      for (const auto& [vb, ib] : fi->ids_by_view) {
        if (va >= vb) continue;
        for (size_t i = 0; i < ia.size(); ++i)
          for (size_t j = 0; j < ib.size(); ++j) {
            const bool truth = ia[i] != 0 && ia[i] == ib[j];
            auto a = subject_of.find({va, static_cast<int>(i)});
            auto b = subject_of.find({vb, static_cast<int>(j)});
            const bool pred =
                a != subject_of.end() && b != subject_of.end() && a->second == b->second;
            tp += truth && pred;
            fpos += !truth && pred;
            fn += truth && !pred;
          }
      }
    if (tp + fpos + fn == 0) continue;
    const double p = tp + fpos ? static_cast<double>(tp) / (tp + fpos) : 0;
    const double r = tp + fn ? static_cast<double>(tp) / (tp + fn) : 0;
    sp += p, sr += r, sf += p + r > 0 ? 2 * p * r / (p + r) : 0;
    ++out.frames;
  }
  if (out.frames)
    out.precision = sp / out.frames, out.recall = sr / out.frames, out.f1 = sf / out.frames;
  return out;
}

}  // namespace csrd
