// The learned re-id metric (XQDA) on synthetic features whose identity lives in a few
// bins while a larger nuisance (lighting, pose, neighbours) moves the others.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "core/rng.h"
#include "pipeline/appearance.h"
#include "pipeline/appearance_metric.h"
#include "pipeline/methods.h"
#include "pipeline/pipeline.h"

namespace csrd {
namespace {

// Histogram-like features: per part, an identity colour in bins 0..5 (small view-to-view
// change) and a strong per-view nuisance spread over bins 6..41, each part normalised as
// appearance_features does. Part 3 is missing (all zeros) for every fourth detection.
std::vector<LabelledFrame> synthetic_frames(int frames, int people, uint64_t seed) {
  Rng rng = Rng::stream({seed, 7});
  std::vector<LabelledFrame> out;
  for (int f = 0; f < frames; ++f) {
    std::vector<VecX> identity(people, VecX::Zero(kAppearanceDims));
    for (auto& id : identity)
      for (int p = 0; p < kAppearanceParts; ++p)
        for (int b = 0; b < 6; ++b) id(p * kAppearanceBinsPerPart + b) = rng.uniform(0.0, 1.0);
    LabelledFrame frame;
    for (int v = 0; v < 2; ++v) {
      LabelledView view;
      for (int i = 0; i < people; ++i) {
        VecX x = identity[i];
        for (int p = 0; p < kAppearanceParts; ++p) {
          auto seg = x.segment(p * kAppearanceBinsPerPart, kAppearanceBinsPerPart);
          for (int b = 0; b < 6; ++b) seg(b) = std::max(0.0, seg(b) + rng.normal(0.0, 0.05));
          for (int b = 6; b < kAppearanceBinsPerPart; ++b) seg(b) = 3.0 * rng.uniform(0.0, 1.0);
          if (p == 3 && i % 4 == 0)
            seg.setZero();
          else
            seg = (seg / seg.sum()).cwiseSqrt();
        }
        view.features.push_back(x);
        view.ids.push_back(i + 1);
      }
      // One false positive per view: a detection without a subject.
      VecX fp = VecX::Constant(kAppearanceDims, 1.0 / std::sqrt(kAppearanceBinsPerPart));
      view.features.push_back(fp);
      view.ids.push_back(0);
      frame.push_back(std::move(view));
    }
    out.push_back(std::move(frame));
  }
  return out;
}

TEST(AppearanceMetric, XqdaFindsTheIdentityBinsThatTheCosineDrownsIn) {
  const auto train = synthetic_frames(60, 10, 1);
  const auto test = synthetic_frames(30, 10, 2);
  AppearanceMetricReport rep;
  const AppearanceMetric m = fit_appearance_metric(train, {}, &rep);
  ASSERT_FALSE(m.empty());
  EXPECT_EQ(rep.train_frames, 60);
  EXPECT_EQ(rep.positive_pairs, 60 * 10);
  EXPECT_EQ(rep.negative_pairs, 60 * (11 * 11 - 10));
  const RetrievalScore learned = retrieval_score(
      test, [&](const VecX& a, const VecX& b) { return m.similarity(m.embed(a), m.embed(b)); });
  const RetrievalScore cosine = retrieval_score(test, appearance_similarity);
  EXPECT_GT(learned.rank1, 0.95);
  EXPECT_LT(cosine.rank1, 0.6);
  EXPECT_GT(learned.auc, 0.98);
  EXPECT_GT(learned.auc, cosine.auc + 0.1);
  // Calibrated into [0, 1]: same pairs above one half on average, different ones below.
  double same = 0, diff = 0;
  int ns = 0, nd = 0;
  for (const auto& frame : test)
    for (size_t i = 0; i < frame[0].features.size(); ++i)
      for (size_t j = 0; j < frame[1].features.size(); ++j) {
        const double s = m.similarity(m.embed(frame[0].features[i]), m.embed(frame[1].features[j]));
        ASSERT_GE(s, 0.0);
        ASSERT_LE(s, 1.0);
        const bool is_same = frame[0].ids[i] != 0 && frame[0].ids[i] == frame[1].ids[j];
        (is_same ? same : diff) += s;
        ++(is_same ? ns : nd);
      }
  EXPECT_GT(same / ns, 0.5);
  EXPECT_LT(diff / nd, 0.5);
}

TEST(AppearanceMetric, MissingPartIsReplacedByItsTrainMean) {
  const AppearanceMetric m = fit_appearance_metric(synthetic_frames(20, 8, 3), {});
  VecX f = synthetic_frames(1, 2, 4)[0][0].features[1];
  VecX filled = f;
  f.segment(2 * kAppearanceBinsPerPart, kAppearanceBinsPerPart).setZero();
  filled.segment(2 * kAppearanceBinsPerPart, kAppearanceBinsPerPart) =
      m.part_mean.segment(2 * kAppearanceBinsPerPart, kAppearanceBinsPerPart);
  EXPECT_LT((m.embed(f) - m.embed(filled)).norm(), 1e-12);
  EXPECT_GT((m.embed(f) - m.embed(synthetic_frames(1, 2, 4)[0][0].features[1])).norm(), 1e-6);
}

TEST(AppearanceMetric, DeterministicAndRoundTripsThroughTheParamsFile) {
  const auto frames = synthetic_frames(30, 8, 5);
  const AppearanceMetric a = fit_appearance_metric(frames, {});
  const AppearanceMetric b = fit_appearance_metric(frames, {});
  EXPECT_EQ(a.projection, b.projection);
  EXPECT_EQ(a.weights, b.weights);
  EXPECT_EQ(a.bias, b.bias);
  TunedParams t;
  t.reid_metric = a;
  t.reid_min_similarity = 0.35;
  t.reid_max_angle_deg = 60;
  const auto path = std::filesystem::temp_directory_path() / "csrd_reid_params.json";
  write_tuned_params(path, t, Json::object());
  const TunedParams r = read_tuned_params(path);
  EXPECT_EQ(r.reid_min_similarity, 0.35);
  EXPECT_EQ(r.reid_max_angle_deg, 60);
  EXPECT_EQ(r.reid_metric.projection, a.projection);
  EXPECT_EQ(r.reid_metric.weights, a.weights);
  EXPECT_EQ(r.reid_metric.part_mean, a.part_mean);
  EXPECT_EQ(r.reid_metric.scale, a.scale);
  std::filesystem::remove(path);
}

TEST(AppearanceMetric, MalformedMetricNamesTheField) {
  AppearanceMetric m = fit_appearance_metric(synthetic_frames(20, 6, 6), {});
  Json j = m.to_json();
  j["feature_dims"] = 10;
  try {
    AppearanceMetric::from_json(JsonView(j, "params.json"));
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("feature_dims"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("params.json"), std::string::npos) << e.what();
  }
  j = m.to_json();
  j["weights"][0] = -1.0;
  EXPECT_THROW(AppearanceMetric::from_json(JsonView(j, "params.json")), InputError);
  j = m.to_json();
  j["projection"].erase(j["projection"].begin());
  EXPECT_THROW(AppearanceMetric::from_json(JsonView(j, "params.json")), InputError);
  // A method that needs the metric says so when the params have none.
  EXPECT_THROW(method_spec("csrd-reid", TunedParams()), InputError);
}

TEST(AppearanceMetric, RetrievalScoreOnAHandMadeCase) {
  // 1-D features, similarity = -|a - b|. View 1: A = 0, B = 4; view 2: B' = 4, A' = 1 and a
  // stranger (no subject) at 0.5, nearer to A than A' is.
  LabelledFrame frame(2);
  auto feat = [](double x) { return VecX::Constant(1, x); };
  frame[0].features = {feat(0.0), feat(4.0)};
  frame[0].ids = {1, 2};
  frame[1].features = {feat(4.0), feat(1.0), feat(0.5)};
  frame[1].ids = {2, 1, 0};
  const auto sim = [](const VecX& a, const VecX& b) { return -std::abs(a(0) - b(0)); };
  const RetrievalScore s = retrieval_score({frame}, sim);
  EXPECT_EQ(s.queries, 4);  // A, B, B', A' (the stranger has no match)
  // A -> stranger (miss); B -> B', B' -> B, A' -> A (hits).
  EXPECT_DOUBLE_EQ(s.rank1, 0.75);
  // Same pairs -1 (A, A') and 0 (B, B'); different -4, -0.5, -3, -3.5: 3 + 4 of 8 wins.
  EXPECT_DOUBLE_EQ(s.auc, 7.0 / 8.0);
  // A tie between a same and a different pair counts half.
  frame[1].features[2] = feat(-1.0);  // stranger now exactly as far from A as A' is
  EXPECT_DOUBLE_EQ(retrieval_score({frame}, sim).auc, 7.5 / 8.0);
}

}  // namespace
}  // namespace csrd
