#include "eval/subject_metrics.h"

#include <set>

#include "core/assignment.h"

namespace csrd {

namespace {
SubjectError subject_error(int frame, int index, const PredictedSubject& p, const TrueSubject& t) {
  SubjectError e;
  e.frame = frame;
  e.predicted_index = index;
  e.gt_id = t.id;
  e.predicted = Pose2{Vec2(p.x, p.y), p.yaw_deg};
  e.truth = t.pose;
  e.error.scored = true;
  e.error.pos = (e.predicted.position - t.pose.position).norm();
  e.error.ori_deg = angle_diff_deg(p.yaw_deg, t.pose.yaw_deg);
  return e;
}

double ratio_percent(double num, double den) { return den > 0 ? 100.0 * num / den : kNaN; }
}  // namespace

IdProtocolFrame score_subjects_id(const EgoTruth& truth, const FramePrediction* prediction,
                                  const FrameDetectionIds* ids) {
  IdProtocolFrame out;
  out.frame = truth.frame;
  if (!prediction) return out;
  std::set<int> seen;
  for (size_t i = 0; i < prediction->subjects.size(); ++i) {
    const PredictedSubject& p = prediction->subjects[i];
    ++out.predicted;
    if (p.detections.empty()) {
      ++out.without_detections;
      continue;
    }
    const DetectionRef& rep = p.detections.front();
    const int id = ids ? ids->id_of(rep.view, rep.index) : 0;
    const TrueSubject* t = id > 0 ? truth.find_subject(id) : nullptr;
    if (!t) {
      ++out.false_detections;
      continue;
    }
    if (!seen.insert(id).second) ++out.duplicates;
    out.errors.push_back(subject_error(truth.frame, static_cast<int>(i), p, *t));
  }
  return out;
}

MatchProtocolFrame score_subjects_match(const EgoTruth& truth, const FramePrediction* prediction,
                                        double gate_m) {
  MatchProtocolFrame out;
  out.frame = truth.frame;
  std::vector<const TrueSubject*> gt;
  for (const auto& s : truth.subjects)
    if (s.visible) gt.push_back(&s);
  out.gt = static_cast<int>(gt.size());
  if (!prediction) return out;
  const auto& subs = prediction->subjects;
  out.predicted = static_cast<int>(subs.size());
  const int rows = out.predicted, cols = out.gt;
  std::vector<double> dist(static_cast<size_t>(rows) * cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      dist[r * cols + c] = (Vec2(subs[r].x, subs[r].y) - gt[c]->pose.position).norm();
  for (const auto& [r, c] : gated_assignment(dist, rows, cols, gate_m))
    out.matched.push_back(subject_error(truth.frame, r, subs[r], *gt[c]));
  // Detection rates at each distance threshold use their own gated assignment, so a
  // tight threshold is not judged on pairs chosen for the looser gate.
  for (size_t t = 0; t < kPosThresholds.size(); ++t)
    out.tp_at[t] = static_cast<int>(gated_assignment(dist, rows, cols, kPosThresholds[t]).size());
  return out;
}

IdSummary summarize_id(const std::vector<IdProtocolFrame>& frames) {
  IdSummary s;
  std::vector<PoseError> errors;
  for (const auto& f : frames) {
    s.predicted += f.predicted;
    s.false_detections += f.false_detections;
    s.without_detections += f.without_detections;
    s.duplicates += f.duplicates;
    for (const auto& e : f.errors) errors.push_back(e.error);
  }
  s.errors = summarize_errors(errors);
  return s;
}

MatchSummary summarize_match(const std::vector<MatchProtocolFrame>& frames) {
  MatchSummary s;
  std::vector<PoseError> errors;
  std::array<int, 3> tp{};
  for (const auto& f : frames) {
    s.gt += f.gt;
    s.predicted += f.predicted;
    s.matched += static_cast<int>(f.matched.size());
    for (const auto& e : f.matched) errors.push_back(e.error);
    for (size_t t = 0; t < 3; ++t) tp[t] += f.tp_at[t];
  }
  s.false_positives = s.predicted - s.matched;
  s.false_negatives = s.gt - s.matched;
  s.errors = summarize_errors(errors);
  for (size_t t = 0; t < 3; ++t) {
    s.precision_percent[t] = ratio_percent(tp[t], s.predicted);
    s.recall_percent[t] = ratio_percent(tp[t], s.gt);
    s.f1_percent[t] = ratio_percent(2.0 * tp[t], s.predicted + s.gt);  // = 2PR / (P + R)
  }
  if (s.gt > 0)
    s.moda_percent = 100.0 * (1.0 - double(s.false_negatives + s.false_positives) / s.gt);
  return s;
}

}  // namespace csrd
