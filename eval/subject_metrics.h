// Metric II, subject registration (eval/README.md), two protocols:
// - `id` (the authors'): a predicted subject takes the ground-truth id of its
//   representative (first) detection through the id sidecar; pooled over all subjects.
//   Duplicates and missed people are not penalised.
// - `match` (strict): per frame a gated Hungarian assignment on BEV distance between
//   predicted subjects and the true subjects visible in at least one view; duplicates
//   are false positives, missed people false negatives.
#pragma once

#include <array>
#include <vector>

#include "core/detections.h"
#include "core/predictions.h"
#include "eval/ego_truth.h"
#include "eval/error_stats.h"

namespace csrd {

struct SubjectError {
  int frame = 0;
  int predicted_index = 0;  // index into the frame's predicted subjects
  int gt_id = 0;
  Pose2 predicted, truth;  // in the reference view's ego frame
  PoseError error;
};

struct IdProtocolFrame {
  int frame = 0;
  std::vector<SubjectError> errors;  // predicted subjects whose representative has an id
  int predicted = 0;
  int false_detections = 0;    // representative without a ground-truth subject
  int without_detections = 0;  // no representative at all (left out like false detections)
  int duplicates = 0;          // subjects whose id an earlier subject of the frame had
};

IdProtocolFrame score_subjects_id(const EgoTruth& truth, const FramePrediction* prediction,
                                  const FrameDetectionIds* ids);

struct MatchProtocolFrame {
  int frame = 0;
  std::vector<SubjectError> matched;  // pairs of the gated assignment
  int gt = 0;                         // true subjects visible in at least one view
  int predicted = 0;
  std::array<int, 3> tp_at{};  // pairs of an assignment gated at each kPosThresholds
  int false_positives() const { return predicted - static_cast<int>(matched.size()); }
  int false_negatives() const { return gt - static_cast<int>(matched.size()); }
};

inline constexpr double kMatchGateM = 2.0;

MatchProtocolFrame score_subjects_match(const EgoTruth& truth, const FramePrediction* prediction,
                                        double gate_m = kMatchGateM);

struct IdSummary {
  ErrorStats errors;
  int predicted = 0, false_detections = 0, without_detections = 0, duplicates = 0;
};
IdSummary summarize_id(const std::vector<IdProtocolFrame>& frames);

struct MatchSummary {
  ErrorStats errors;  // over matched pairs
  int gt = 0, predicted = 0, matched = 0, false_positives = 0, false_negatives = 0;
  std::array<double, 3> precision_percent{}, recall_percent{}, f1_percent{};  // at kPosThresholds
  double moda_percent = kNaN;  // 1 - (FN + FP) / GT, at the gate
};
MatchSummary summarize_match(const std::vector<MatchProtocolFrame>& frames);

}  // namespace csrd
