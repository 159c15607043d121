// Hand-computed values for every metric (eval/README.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "core/assignment.h"
#include "core/association_scoring.h"
#include "core/error.h"
#include "core/rng.h"
#include "eval/camera_metrics.h"
#include "eval/evaluation.h"
#include "eval/geometric_similarity.h"
#include "eval/subject_metrics.h"
#include "tests/eval/eval_fixtures.h"

namespace csrd {
namespace {

using testing::Cam;
using testing::Sub;

// Reference camera at the world origin looking along +x: its ego frame is the world.
const Cam kRef{1, 0, 0, 0};

EvalResult run(const std::vector<testing::FixtureFrame>& frames,
               const std::vector<FramePrediction>& preds) {
  const EvalData d = testing::make_data(frames, testing::make_predictions(preds));
  validate_eval_data(d, "test");
  EvalOptions o;
  return evaluate(d, o);
}

TEST(EgoTruth, ExpressesWorldPosesInTheReferenceCamerasFrame) {
  // Reference at (10, 5) looking along world +y: world +y is ego +x, world -x is ego +y.
  const auto f = testing::make_frame(0, {{1, 10, 5, 90}, {2, 10, 8, 90}}, {{7, 9, 5, 180}}, {});
  const EgoTruth t = ego_truth(f.annotation, 1);
  ASSERT_EQ(t.cameras.size(), 1u);
  EXPECT_NEAR(t.cameras[0].pose.position.x(), 3.0, 1e-9);
  EXPECT_NEAR(t.cameras[0].pose.position.y(), 0.0, 1e-9);
  EXPECT_NEAR(t.cameras[0].pose.yaw_deg, 0.0, 1e-9);
  EXPECT_NEAR(t.subjects[0].pose.position.x(), 0.0, 1e-9);
  EXPECT_NEAR(t.subjects[0].pose.position.y(), 1.0, 1e-9);  // to the reference's left
  EXPECT_NEAR(t.subjects[0].pose.yaw_deg, 90.0, 1e-9);
  EXPECT_FALSE(t.subjects[0].visible);  // seen in no view
  EXPECT_THROW(ego_truth(f.annotation, 3), InputError);
}

TEST(CameraMetrics, OffByPointSevenMetersMissesHalfAndHitsOne) {
  const auto f = testing::make_frame(0, {kRef, {2, 4, 0, 0}}, {}, {});
  FramePrediction p = testing::perfect_prediction(f);
  p.cameras[0].x += 0.42;  // (0.42, 0.56) has length exactly 0.7
  p.cameras[0].y += 0.56;
  const EvalResult r = run({f}, {p});
  EXPECT_NEAR(r.cameras.pos_avg, 0.7, 1e-9);
  EXPECT_EQ(r.cameras.pos_at_percent[0], 0.0);    // 0.7 >= 0.5
  EXPECT_EQ(r.cameras.pos_at_percent[1], 100.0);  // 0.7 < 1
  EXPECT_EQ(r.cameras.pos_at_percent[2], 100.0);
  EXPECT_EQ(r.cameras.ori_at_percent[0], 100.0);
}

TEST(CameraMetrics, YawWrapsAcrossPlusMinus180) {
  const auto f = testing::make_frame(0, {kRef, {2, 4, 0, 179}}, {}, {});
  FramePrediction p = testing::perfect_prediction(f);
  p.cameras[0].yaw_deg = -179.0;
  const EvalResult r = run({f}, {p});
  EXPECT_NEAR(r.cameras.ori_avg_deg, 2.0, 1e-9);
  EXPECT_EQ(r.cameras.ori_at_percent[0], 100.0);
  // Yaw outside (-180, 180] but inside [-360, 360] is accepted: -181.5 = 178.5.
  p.cameras[0].yaw_deg = -181.5;
  EXPECT_NEAR(run({f}, {p}).cameras.ori_avg_deg, 0.5, 1e-9);
}

TEST(CameraMetrics, MissingCameraIsAMissAtEveryThresholdAndLowersCoverage) {
  const auto f = testing::make_frame(0, {kRef, {2, 4, 0, 0}, {3, 0, 4, 90}}, {}, {});
  FramePrediction p = testing::perfect_prediction(f);
  p.cameras.pop_back();  // view 3 not output; view 2 exact
  const EvalResult r = run({f}, {p});
  EXPECT_EQ(r.cameras.expected, 2);
  EXPECT_EQ(r.cameras.scored, 1);
  EXPECT_DOUBLE_EQ(r.cameras.coverage_percent(), 50.0);
  EXPECT_DOUBLE_EQ(r.cameras.pos_avg, 0.0);  // the miss is not in the means
  for (int t = 0; t < 3; ++t) {
    EXPECT_DOUBLE_EQ(r.cameras.pos_at_percent[t], 50.0);
    EXPECT_DOUBLE_EQ(r.cameras.ori_at_percent[t], 50.0);
  }
  // A frame not in the submission: every camera missed, means undefined.
  const EvalResult none = run({f}, {});
  EXPECT_EQ(none.cameras.scored, 0);
  EXPECT_DOUBLE_EQ(none.cameras.pos_at_percent[2], 0.0);
  EXPECT_TRUE(std::isnan(none.cameras.pos_avg));
}

// Two views, three subjects all seen in both views (detection k of each view = id k+1).
testing::FixtureFrame three_subjects() {
  return testing::make_frame(0, {kRef, {2, 6, 0, 180}},
                             {{1, 3, -2, 0}, {2, 3, 0, 90}, {3, 3, 2, -90}},
                             {{1, {1, 2, 3}}, {2, {1, 2, 3}}});
}

TEST(SubjectMetrics, DuplicateChangesNothingUnderIdAndAddsOneFalsePositiveUnderMatch) {
  const auto f = three_subjects();
  FramePrediction p = testing::perfect_prediction(f);
  for (auto& s : p.subjects) s.x += 0.3;  // every subject 0.3 m off
  // Subject 1 is built from detections (1,0) and (2,0); the duplicate takes (2,0).
  FramePrediction dup = p;
  dup.subjects[0].detections = {{1, 0}};
  dup.subjects.push_back(dup.subjects[0]);
  dup.subjects.back().detections = {{2, 0}};
  const EvalResult a = run({f}, {p}), b = run({f}, {dup});

  EXPECT_NEAR(a.subjects_id.errors.pos_avg, 0.3, 1e-9);
  EXPECT_NEAR(b.subjects_id.errors.pos_avg, 0.3, 1e-9);
  EXPECT_EQ(a.subjects_id.errors.pos_at_percent, b.subjects_id.errors.pos_at_percent);
  EXPECT_EQ(a.subjects_id.errors.ori_at_percent, b.subjects_id.errors.ori_at_percent);
  EXPECT_EQ(b.subjects_id.duplicates, 1);  // reported, not penalised

  EXPECT_EQ(a.subjects_match.false_positives, 0);
  EXPECT_EQ(b.subjects_match.false_positives, 1);
  EXPECT_EQ(b.subjects_match.false_negatives, 0);
  EXPECT_DOUBLE_EQ(a.subjects_match.precision_percent[0], 100.0);
  EXPECT_DOUBLE_EQ(b.subjects_match.precision_percent[0], 75.0);  // 3 TP of 4 predicted
  EXPECT_DOUBLE_EQ(b.subjects_match.recall_percent[0], 100.0);
  EXPECT_NEAR(b.subjects_match.f1_percent[0], 100.0 * 2 * 0.75 / 1.75, 1e-9);
  EXPECT_NEAR(b.subjects_match.moda_percent, 100.0 * (1.0 - 1.0 / 3.0), 1e-9);
}

TEST(SubjectMetrics, IdProtocolLeavesFalseDetectionsOutAndMatchCountsMisses) {
  // View 1 has a false detection (index 3, id 0); subject 3 exists but is not predicted.
  const auto f =
      testing::make_frame(0, {kRef, {2, 6, 0, 180}}, {{1, 3, -2, 0}, {2, 3, 0, 90}, {3, 3, 2, -90}},
                          {{1, {1, 2, 3, 0}}, {2, {1, 2, 3}}});
  FramePrediction p = testing::perfect_prediction(f);
  p.subjects.pop_back();                                           // subject 3 missed
  p.subjects.push_back({20.0, 20.0, 0.0, {{1, 3}}});               // from the false detection
  p.subjects[1].yaw_deg = wrap_deg(p.subjects[1].yaw_deg + 12.0);  // subject 2: 12 deg off
  const EvalResult r = run({f}, {p});
  EXPECT_EQ(r.subjects_id.predicted, 3);
  EXPECT_EQ(r.subjects_id.false_detections, 1);
  EXPECT_EQ(r.subjects_id.errors.scored, 2);
  EXPECT_NEAR(r.subjects_id.errors.ori_avg_deg, 6.0, 1e-9);  // (0 + 12) / 2
  EXPECT_DOUBLE_EQ(r.subjects_id.errors.ori_at_percent[0], 50.0);
  EXPECT_DOUBLE_EQ(r.subjects_id.errors.ori_at_percent[2], 100.0);
  EXPECT_EQ(r.subjects_match.matched, 2);
  EXPECT_EQ(r.subjects_match.false_positives, 1);  // the far false detection
  EXPECT_EQ(r.subjects_match.false_negatives, 1);  // subject 3
  EXPECT_NEAR(r.subjects_match.moda_percent, 100.0 / 3.0, 1e-9);
}

TEST(SubjectMetrics, MatchUsesOptimalAssignmentNotGreedy) {
  // Truth A (0,0), B (1.5,0); predictions P (0.8,0), Q (-0.9,0). Greedy on the closest
  // pair takes P-A (0.8) and leaves Q 2.4 m from B (outside the 2 m gate): 1 match.
  // The assignment takes Q-A (0.9) and P-B (0.7): 2 matches.
  EgoTruth t;
  t.subjects = {{1, {Vec2(0, 0), 0}, true}, {2, {Vec2(1.5, 0), 0}, true}};
  FramePrediction p;
  p.subjects = {{0.8, 0, 0, {}}, {-0.9, 0, 0, {}}};
  const MatchProtocolFrame m = score_subjects_match(t, &p);
  ASSERT_EQ(m.matched.size(), 2u);
  std::vector<double> errors = {m.matched[0].error.pos, m.matched[1].error.pos};
  std::sort(errors.begin(), errors.end());
  EXPECT_NEAR(errors[0], 0.7, 1e-9);
  EXPECT_NEAR(errors[1], 0.9, 1e-9);
  EXPECT_EQ(m.tp_at[0], 0);  // nothing within 0.5 m
  EXPECT_EQ(m.tp_at[1], 2);  // both within 1 m
  // Invisible subjects are not in the match ground truth.
  t.subjects[1].visible = false;
  EXPECT_EQ(score_subjects_match(t, &p).gt, 1);
}

TEST(Hungarian, MatchesBruteForceOnRandomMatrices) {
  Rng rng(7);
  for (int trial = 0; trial < 300; ++trial) {
    const int rows = rng.uniform_int(1, 6), cols = rng.uniform_int(1, 6);
    std::vector<double> c(rows * cols);
    for (double& v : c) v = rng.uniform_int(0, 3) == 0 ? 9.0 : rng.uniform(0.0, 3.0);
    const auto a = min_cost_assignment(c, rows, cols);
    double got = 0;
    int assigned = 0;
    std::vector<int> used(cols, 0);
    for (int r = 0; r < rows; ++r)
      if (a[r] >= 0) {
        got += c[r * cols + a[r]];
        ++assigned;
        EXPECT_EQ(used[a[r]]++, 0);
      }
    EXPECT_EQ(assigned, std::min(rows, cols));
    // Brute force over permutations of the larger side.
    const int n = std::max(rows, cols);
    std::vector<int> perm(n);
    std::iota(perm.begin(), perm.end(), 0);
    double best = 1e18;
    do {
      double s = 0;
      for (int r = 0; r < rows; ++r)
        if (rows <= cols) s += c[r * cols + perm[r]];
      if (rows > cols)
        for (int col = 0; col < cols; ++col) s += c[perm[col] * cols + col];
      best = std::min(best, s);
    } while (std::next_permutation(perm.begin(), perm.end()));
    EXPECT_NEAR(got, best, 1e-9) << "trial " << trial;
  }
}

TEST(Hungarian, GatedAssignmentPrefersMorePairsAndDropsPairsOutsideTheGate) {
  // rows x cols = 2 x 2: [[0.1, 1.0], [0.2, 5.0]]: the cheapest pair (0,0) alone would
  // leave row 1 only its 5.0 column; max cardinality within gate 2 is (0,1) + (1,0).
  const auto pairs = gated_assignment({0.1, 1.0, 0.2, 5.0}, 2, 2, 2.0);
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[0], std::make_pair(0, 1));
  EXPECT_EQ(pairs[1], std::make_pair(1, 0));
  EXPECT_TRUE(gated_assignment({3.0, 4.0}, 1, 2, 2.0).empty());
  EXPECT_TRUE(gated_assignment({}, 0, 3, 2.0).empty());
}

TEST(AssociationMetrics, ThreeViewsWithOneWrongMerge) {
  // Subjects A (id 1) and B (id 2) are seen in views 1, 2 and 3 (index 0 = A, 1 = B).
  // True pairs: A12 A13 A23 B12 B13 B23 = 6.
  // Prediction S1 = {A1, A2, A3, B3} (B3 wrongly merged), S2 = {B1, B2}.
  // Predicted pairs of S1: A1-A2 A1-A3 A2-A3 (TP) and A1-B3 A2-B3 (FP); of S2: B1-B2 (TP).
  // TP = 4, FP = 2, FN = B1-B3 and B2-B3 = 2 -> P = R = F1 = 4/6.
  const auto f =
      testing::make_frame(0, {kRef, {2, 5, 0, 180}, {3, 3, 3, -90}}, {{1, 2, 0, 0}, {2, 3, 0, 0}},
                          {{1, {1, 2}}, {2, {1, 2}}, {3, {1, 2}}});
  FramePrediction p = testing::perfect_prediction(f);
  p.subjects[0].detections = {{1, 0}, {2, 0}, {3, 0}, {3, 1}};
  p.subjects[1].detections = {{1, 1}, {2, 1}};
  const AssociationFrame a = score_association(0, &p, f.ids);
  EXPECT_EQ(a.counts.tp, 4);
  EXPECT_EQ(a.counts.fp, 2);
  EXPECT_EQ(a.counts.fn, 2);
  const auto prf = frame_prf(a.counts);
  ASSERT_TRUE(prf);
  EXPECT_NEAR(prf->precision, 100.0 * 4 / 6, 1e-9);
  EXPECT_NEAR(prf->recall, 100.0 * 4 / 6, 1e-9);
  EXPECT_NEAR(prf->f1, 100.0 * 4 / 6, 1e-9);
  // Per view pair: (1,3) has A1-A3 TP, A1-B3 FP, B1-B3 FN.
  const PairCounts c13 = a.by_view_pair.at({1, 3});
  EXPECT_EQ(c13.tp, 1);
  EXPECT_EQ(c13.fp, 1);
  EXPECT_EQ(c13.fn, 1);
  // The perfect association scores 100.
  const auto perfect = testing::perfect_prediction(f);
  EXPECT_NEAR(frame_prf(score_association(0, &perfect, f.ids).counts)->f1, 100.0, 1e-9);
}

TEST(AssociationMetrics, FrameRulesAndMeanVersusPooled) {
  EXPECT_FALSE(frame_prf({0, 0, 0}));               // nothing true, nothing predicted: skipped
  EXPECT_DOUBLE_EQ(frame_prf({0, 3, 0})->f1, 0.0);  // only predicted pairs
  EXPECT_DOUBLE_EQ(frame_prf({0, 0, 2})->f1, 0.0);  // only true pairs
  // Frame 1: TP 1, FP 0, FN 0 -> F1 100. Frame 2: TP 1, FP 3, FN 0 -> P 25, R 100, F1 40.
  // Mean F1 = 70; pooled TP 2 FP 3 FN 0 -> P 40, R 100, F1 = 2*40*100/140.
  AssociationFrame f1, f2, f3;
  f1.counts = {1, 0, 0};
  f2.counts = {1, 3, 0};
  const AssociationSummary s = summarize_association({f1, f2, f3});
  EXPECT_EQ(s.frames_scored, 2);
  EXPECT_NEAR(s.frame_mean.f1, 70.0, 1e-9);
  EXPECT_NEAR(s.frame_mean.precision, 62.5, 1e-9);
  EXPECT_NEAR(s.pooled_prf.precision, 40.0, 1e-9);
  EXPECT_NEAR(s.pooled_prf.f1, 8000.0 / 140.0, 1e-9);
}

TEST(GeometricSimilarity, HandComputedAndInvariant) {
  // Truth distances 1, 1, sqrt2 -> /sqrt2; prediction distances 2, 1, sqrt5 -> /sqrt5.
  // cos = (2/sqrt10 + 1/sqrt10 + 1) / (sqrt2 * sqrt2) = (3/sqrt10 + 1) / 2.
  const std::vector<Vec2> truth = {{0, 0}, {1, 0}, {0, 1}};
  const std::vector<Vec2> pred = {{0, 0}, {2, 0}, {0, 1}};
  EXPECT_NEAR(*geometric_similarity(pred, truth), (3.0 / std::sqrt(10.0) + 1.0) / 2.0, 1e-12);
  // Scaled x3, rotated 40 deg, reflected and shifted: identical shape -> 1.
  std::vector<Vec2> moved;
  const Eigen::Rotation2Dd rot(deg_to_rad(40.0));
  for (const auto& p : truth) moved.push_back(rot * Vec2(3 * p.x(), -3 * p.y()) + Vec2(7, -2));
  EXPECT_NEAR(*geometric_similarity(moved, truth), 1.0, 1e-12);
  EXPECT_FALSE(geometric_similarity({{1, 1}}, {{0, 0}}));
  EXPECT_FALSE(geometric_similarity({{1, 1}, {1, 1}}, {{0, 0}, {1, 0}}));
}

}  // namespace
}  // namespace csrd
