#include "core/association_scoring.h"

namespace csrd {

std::optional<Prf> frame_prf(const PairCounts& c, double scale) {
  const int64_t predicted = c.tp + c.fp, truth = c.tp + c.fn;
  if (predicted == 0 && truth == 0) return std::nullopt;
  if (predicted == 0 || truth == 0) return Prf{0.0, 0.0, 0.0};
  return pooled_prf(c, scale);
}

Prf pooled_prf(const PairCounts& c, double scale) {
  Prf r;
  if (c.tp + c.fp > 0) r.precision = scale * c.tp / double(c.tp + c.fp);
  if (c.tp + c.fn > 0) r.recall = scale * c.tp / double(c.tp + c.fn);
  if (c.tp + c.fp > 0 && c.tp + c.fn > 0)
    r.f1 = c.tp == 0 ? 0.0 : 2.0 * r.precision * r.recall / (r.precision + r.recall);
  return r;
}

AssociationFrame score_association(int frame, const FramePrediction* prediction,
                                   const FrameDetectionIds& ids) {
  AssociationFrame out;
  out.frame = frame;
  // Predicted subject of every detection (-1 = not used by any subject).
  std::map<int, std::vector<int>> subject_of;
  for (const auto& [view, list] : ids.ids_by_view) subject_of[view].assign(list.size(), -1);
  if (prediction) {
    for (size_t s = 0; s < prediction->subjects.size(); ++s)
      for (const DetectionRef& d : prediction->subjects[s].detections) {
        auto it = subject_of.find(d.view);
        if (it != subject_of.end() && d.index >= 0 && d.index < int(it->second.size()))
          it->second[d.index] = static_cast<int>(s);
      }
  }
  for (auto u = ids.ids_by_view.begin(); u != ids.ids_by_view.end(); ++u) {
    const std::vector<int>& su = subject_of[u->first];
    for (auto w = std::next(u); w != ids.ids_by_view.end(); ++w) {
      const std::vector<int>& sw = subject_of[w->first];
      PairCounts c;
      for (size_t a = 0; a < u->second.size(); ++a)
        for (size_t b = 0; b < w->second.size(); ++b) {
          const bool positive = su[a] >= 0 && su[a] == sw[b];
          const bool same = u->second[a] > 0 && u->second[a] == w->second[b];
          c.tp += positive && same;
          c.fp += positive && !same;
          c.fn += !positive && same;
        }
      out.by_view_pair[{u->first, w->first}] = c;
      out.counts.add(c);
    }
  }
  return out;
}

AssociationSummary summarize_association(const std::vector<AssociationFrame>& frames,
                                         double scale) {
  AssociationSummary s;
  double p = 0, r = 0, f = 0;
  for (const auto& fr : frames) {
    ++s.frames;
    s.pooled.add(fr.counts);
    if (auto prf = frame_prf(fr.counts, scale)) {
      ++s.frames_scored;
      p += prf->precision;
      r += prf->recall;
      f += prf->f1;
    }
  }
  if (s.frames_scored)
    s.frame_mean = {p / s.frames_scored, r / s.frames_scored, f / s.frames_scored};
  s.pooled_prf = pooled_prf(s.pooled, scale);
  return s;
}

}  // namespace csrd
