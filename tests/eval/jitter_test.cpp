// Seeded "jittered ground truth": predictions = truth + noise of known magnitude in a
// random direction / with a random sign, so every metric has an exact expected value
// however the random draws fall. Each expectation carries the line explaining it.
#include <gtest/gtest.h>

#include "core/rng.h"
#include "eval/evaluation.h"
#include "eval/metrics_report.h"
#include "tests/eval/eval_fixtures.h"

namespace csrd {
namespace {

constexpr int kFrames = 20, kSubjects = 10, kOmittedFrame = 7;

struct Jittered {
  std::vector<testing::FixtureFrame> frames;
  Predictions predictions;
};

Vec2 jitter(Rng& rng, double length) {
  const double a = rng.uniform(-180.0, 180.0);
  return length * heading_vector(a);
}
double sign(Rng& rng) { return rng.bernoulli(0.5) ? 1.0 : -1.0; }

Jittered make_jittered(uint64_t seed) {
  Jittered j;
  std::vector<FramePrediction> preds;
  for (int f = 0; f < kFrames; ++f) {
    Rng rng = Rng::stream({seed, kFrameStream, uint64_t(f)});
    const Vec2 centre(rng.uniform(-20, 20), rng.uniform(-20, 20));
    std::vector<testing::Cam> cams;
    for (int v = 1; v <= 3; ++v)
      cams.push_back({v, centre.x() + rng.uniform(-12, 12), centre.y() + rng.uniform(-12, 12),
                      rng.uniform(-180, 180)});
    std::vector<testing::Sub> subs;
    // A 5 x 2 grid with 4 m spacing: noise below 1 m never makes another subject closer.
    for (int i = 0; i < kSubjects; ++i)
      subs.push_back({i + 1, centre.x() + 4.0 * (i % 5) - 8.0, centre.y() + 4.0 * (i / 5) - 2.0,
                      rng.uniform(-180, 180)});
    std::map<int, std::vector<int>> visible;
    for (int i = 0; i < kSubjects; ++i) {
      if (i < 8) visible[1].push_back(i + 1);
      if (i >= 2) visible[2].push_back(i + 1);
      if (i % 2 == 0) visible[3].push_back(i + 1);
    }
    visible[2].push_back(0);  // one false detection per frame
    j.frames.push_back(testing::make_frame(f, cams, subs, visible));
    if (f == kOmittedFrame) continue;

    FramePrediction p = testing::perfect_prediction(j.frames.back());
    for (auto& c : p.cameras) {
      const bool near = c.view == 2;
      const Vec2 d = jitter(rng, near ? 0.3 : 1.2);
      c.x += d.x();
      c.y += d.y();
      c.yaw_deg = wrap_deg(c.yaw_deg + sign(rng) * (near ? 4.0 : 12.0));
    }
    for (size_t s = 0; s < p.subjects.size(); ++s) {
      const bool even = s % 2 == 0;
      const Vec2 d = jitter(rng, even ? 0.2 : 0.8);
      p.subjects[s].x += d.x();
      p.subjects[s].y += d.y();
      p.subjects[s].yaw_deg = wrap_deg(p.subjects[s].yaw_deg + sign(rng) * (even ? 3.0 : 20.0));
    }
    const int false_index = static_cast<int>(j.frames.back().ids.ids_by_view.at(2).size()) - 1;
    p.subjects.push_back({60.0, 60.0, 0.0, {{2, false_index}}});  // far from everyone
    preds.push_back(p);
  }
  j.predictions = testing::make_predictions(preds);
  return j;
}

TEST(Jittered, KnownNoiseGivesExpectedMetrics) {
  const Jittered j = make_jittered(20240617);
  const EvalData d = testing::make_data(j.frames, j.predictions);
  validate_eval_data(d, "test");
  const EvalResult r = evaluate(d, EvalOptions{});
  const double eps = 1e-6;

  // 20 frames, frame 7 left out of the submission.
  EXPECT_EQ(r.frames_expected, 20);
  EXPECT_EQ(r.frames_predicted, 19);

  // Cameras: 2 per frame = 40 expected; frame 7's two are misses -> 38 scored, 95 %.
  EXPECT_EQ(r.cameras.expected, 40);
  EXPECT_EQ(r.cameras.scored, 38);
  EXPECT_NEAR(r.cameras.coverage_percent(), 95.0, eps);
  // View 2 is 0.3 m / 4 deg off, view 3 1.2 m / 12 deg: means (0.3 + 1.2) / 2, (4 + 12) / 2.
  EXPECT_NEAR(r.cameras.pos_avg, 0.75, eps);
  EXPECT_NEAR(r.cameras.ori_avg_deg, 8.0, eps);
  // @0.5 and @1: only view 2 of 19 frames = 19 / 40; @1.5: both views of 19 frames = 38 / 40.
  EXPECT_NEAR(r.cameras.pos_at_percent[0], 47.5, eps);
  EXPECT_NEAR(r.cameras.pos_at_percent[1], 47.5, eps);
  EXPECT_NEAR(r.cameras.pos_at_percent[2], 95.0, eps);
  // @5 and @10: 4 deg in, 12 deg out -> 19 / 40; @15: both -> 38 / 40.
  EXPECT_NEAR(r.cameras.ori_at_percent[0], 47.5, eps);
  EXPECT_NEAR(r.cameras.ori_at_percent[1], 47.5, eps);
  EXPECT_NEAR(r.cameras.ori_at_percent[2], 95.0, eps);

  // id protocol: 19 frames x 10 subjects scored; the 19 false-detection subjects left out.
  const IdSummary& id = r.subjects_id;
  EXPECT_EQ(id.errors.scored, 190);
  EXPECT_EQ(id.false_detections, 19);
  EXPECT_EQ(id.duplicates, 0);
  // Half the subjects 0.2 m / 3 deg off, half 0.8 m / 20 deg: means 0.5 m and 11.5 deg.
  EXPECT_NEAR(id.errors.pos_avg, 0.5, eps);
  EXPECT_NEAR(id.errors.ori_avg_deg, 11.5, eps);
  // 0.2 < 0.5 <= 0.8 < 1: 50 % within 0.5 m, all within 1 and 1.5 m (misses not counted).
  EXPECT_NEAR(id.errors.pos_at_percent[0], 50.0, eps);
  EXPECT_NEAR(id.errors.pos_at_percent[1], 100.0, eps);
  EXPECT_NEAR(id.errors.pos_at_percent[2], 100.0, eps);
  // 3 deg is within 5, 10 and 15; 20 deg within none: 50 % at every threshold.
  for (int t = 0; t < 3; ++t) EXPECT_NEAR(id.errors.ori_at_percent[t], 50.0, eps);

  // match protocol: 20 x 10 visible true subjects; 19 x 11 predicted; 190 matched.
  const MatchSummary& m = r.subjects_match;
  EXPECT_EQ(m.gt, 200);
  EXPECT_EQ(m.predicted, 209);
  EXPECT_EQ(m.matched, 190);
  EXPECT_EQ(m.false_positives, 19);  // the far false detections
  EXPECT_EQ(m.false_negatives, 10);  // frame 7's subjects
  // Matched errors are the id protocol's ones.
  EXPECT_NEAR(m.errors.pos_avg, 0.5, eps);
  // At 0.5 m only the 95 subjects 0.2 m off are true positives; at 1 m all 190.
  EXPECT_NEAR(m.precision_percent[0], 100.0 * 95 / 209, eps);
  EXPECT_NEAR(m.recall_percent[0], 100.0 * 95 / 200, eps);
  EXPECT_NEAR(m.precision_percent[1], 100.0 * 190 / 209, eps);
  EXPECT_NEAR(m.recall_percent[1], 95.0, eps);
  EXPECT_NEAR(m.f1_percent[1], 100.0 * 2 * 190 / 409, eps);
  // MODA = 1 - (10 FN + 19 FP) / 200.
  EXPECT_NEAR(m.moda_percent, 85.5, eps);

  // Association is perfect where predicted (F1 100) and 0 in frame 7, which has true pairs
  // but no predicted ones: frame mean 19 / 20 of 100; pooled precision 100, recall 95.
  EXPECT_EQ(r.association.frames_scored, 20);
  EXPECT_NEAR(r.association.frame_mean.f1, 95.0, eps);
  EXPECT_NEAR(r.association.frame_mean.precision, 95.0, eps);
  EXPECT_NEAR(r.association.pooled_prf.precision, 100.0, eps);
  EXPECT_NEAR(r.association.pooled_prf.recall, 95.0, eps);
  EXPECT_NEAR(r.association.pooled_prf.f1, 2 * 100.0 * 95.0 / 195.0, eps);

  // Geometric similarity: 19 frames; noise of at most 0.8 m on a 16 m wide grid keeps the
  // shape close to, but not exactly, the truth's.
  EXPECT_EQ(r.geometric_similarity.frames_scored, 19);
  EXPECT_GT(r.geometric_similarity.mean_percent, 95.0);
  EXPECT_LT(r.geometric_similarity.mean_percent, 100.0);

  // Another seed moves every draw but no expected value.
  const Jittered j2 = make_jittered(99);
  const EvalResult r2 = evaluate(testing::make_data(j2.frames, j2.predictions), EvalOptions{});
  EXPECT_NEAR(r2.cameras.pos_avg, 0.75, eps);
  EXPECT_NEAR(r2.subjects_match.moda_percent, 85.5, eps);
}

TEST(Jittered, ReportFilesHoldTheNumbers) {
  const Jittered j = make_jittered(20240617);
  const EvalData d = testing::make_data(j.frames, j.predictions);
  const EvalResult r = evaluate(d, EvalOptions{});
  const auto dir = testing::temp_dir("jitter_report");
  ReportOptions o;
  o.per_frame = o.per_pair = true;
  o.command = "csrd eval (test)";
  const auto files = write_metrics_report(dir, r, o);
  EXPECT_EQ(files.size(), 4u);
  const Json mj = read_json_file(dir / "metrics.json");
  EXPECT_EQ(mj["dataset_id"], testing::kFixtureDatasetId);
  EXPECT_EQ(mj["method"], "fixture-method");
  EXPECT_EQ(mj["protocol"], "all");
  EXPECT_NEAR(mj["metrics"]["Cam.Pos.Avg"].get<double>(), 0.75, 1e-6);
  EXPECT_NEAR(mj["metrics"]["Match.MODA"].get<double>(), 85.5, 1e-6);
  EXPECT_EQ(mj["counts"]["subjects_id"]["false_detections"], 19);
  EXPECT_EQ(mj["per_frame"].size(), 20u);
  EXPECT_TRUE(mj["per_frame"][kOmittedFrame]["metrics"]["Cam.Pos.Avg"].is_null());
  // Per view pair: camera (1, 2) is always 0.3 m off, (1, 3) 1.2 m.
  const Json& pc = mj["per_pair"]["cameras"];
  ASSERT_EQ(pc.size(), 2u);
  EXPECT_NEAR(pc[0]["pos_avg_m"].get<double>(), 0.3, 1e-6);
  EXPECT_NEAR(pc[1]["pos_avg_m"].get<double>(), 1.2, 1e-6);
  EXPECT_EQ(mj["per_pair"]["association"].size(), 3u);  // (1,2) (1,3) (2,3)
  const std::string table = metrics_table(r);
  for (const char* col : {"Cam.Pos.Avg", "Cam.Ori@15", "Sub.Pos@1", "Precision", "F1", "MODA"})
    EXPECT_NE(table.find(col), std::string::npos) << col;
  const std::string csv = read_file_bytes(dir / "metrics.csv");
  EXPECT_EQ(csv.rfind("method,dataset,split,protocol,Cam.Pos.Avg", 0), 0u);
  // Keep the files for a look with the CLI (csrd eval / viz on the same data).
  testing::write_fixture(dir / "data", d);
}

}  // namespace
}  // namespace csrd
