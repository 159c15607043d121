// Regression baselines: the comparison's direction and tolerance rules, the file round
// trip with its history, and the errors a broken baseline gives.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/error.h"
#include "core/json_io.h"
#include "suite/regression.h"

namespace csrd {
namespace {

RegressionBaseline toy_baseline() {
  RegressionBaseline b;
  b.name = "toy";
  b.methods = {"bevsee"};
  b.dataset_id = "csrd2-000000000000";
  b.tolerances = {{"Cam.Pos.Avg", 0.25}, {"F1", 2.5}, {"GeoSim", 1.5}, {"Sub.Pos@1", 2.5}};
  b.metrics["bevsee"] = {
      {"Cam.Pos.Avg", 3.0}, {"F1", 50.0}, {"GeoSim", std::nan("")}, {"Sub.Pos@1", 40.0}};
  return b;
}

const MetricChange& change_of(const RegressionReport& r, const std::string& metric) {
  for (const auto& c : r.changes)
    if (c.metric == metric) return c;
  ADD_FAILURE() << "no change row for " << metric;
  static MetricChange none;
  return none;
}

TEST(Regression, IdenticalMetricsPass) {
  const RegressionBaseline b = toy_baseline();
  const RegressionReport r = compare_to_baseline(b, b.metrics, b.dataset_id);
  EXPECT_FALSE(r.failed());
  EXPECT_EQ(r.same, 4);  // NaN on both sides counts as unchanged
  EXPECT_NE(regression_table(r).find("OK: 0 worse"), std::string::npos);
}

TEST(Regression, DirectionAndToleranceDecideTheStatus) {
  const RegressionBaseline b = toy_baseline();
  MethodMetrics m = b.metrics;
  m["bevsee"]["Cam.Pos.Avg"] = 3.2;  // lower is better: worse by 0.2 <= 0.25
  m["bevsee"]["F1"] = 47.0;          // higher is better: worse by 3 > 2.5
  m["bevsee"]["Sub.Pos@1"] = 45.0;   // better
  const RegressionReport r = compare_to_baseline(b, m, b.dataset_id);
  EXPECT_EQ(change_of(r, "Cam.Pos.Avg").status, ChangeStatus::kWithinTolerance);
  EXPECT_EQ(change_of(r, "F1").status, ChangeStatus::kWorse);
  EXPECT_NEAR(change_of(r, "F1").delta, -3.0, 1e-12);
  EXPECT_EQ(change_of(r, "Sub.Pos@1").status, ChangeStatus::kBetter);
  EXPECT_TRUE(r.failed());
  const std::string table = regression_table(r);
  // The failing row comes first and names method, metric and both values.
  const size_t worse = table.find("WORSE"), within = table.find("within tolerance");
  ASSERT_NE(worse, std::string::npos);
  ASSERT_NE(within, std::string::npos);
  EXPECT_LT(worse, within);
  EXPECT_NE(table.find("50.000"), std::string::npos);
  EXPECT_NE(table.find("47.000"), std::string::npos);
  EXPECT_NE(table.find("REGRESSION: 1 worse"), std::string::npos);

  m["bevsee"]["Cam.Pos.Avg"] = 3.3;  // now beyond 0.25 in the lower-is-better direction
  EXPECT_EQ(change_of(compare_to_baseline(b, m, b.dataset_id), "Cam.Pos.Avg").status,
            ChangeStatus::kWorse);
}

TEST(Regression, VanishedMetricOrMethodFails) {
  const RegressionBaseline b = toy_baseline();
  MethodMetrics m = b.metrics;
  m["bevsee"]["F1"] = std::nan("");
  EXPECT_EQ(change_of(compare_to_baseline(b, m, b.dataset_id), "F1").status,
            ChangeStatus::kMissing);
  const RegressionReport gone = compare_to_baseline(b, MethodMetrics{}, b.dataset_id);
  EXPECT_TRUE(gone.failed());
  EXPECT_EQ(gone.missing, 3);  // GeoSim was NaN before too
}

TEST(Regression, ChangedDatasetIsSaid) {
  const RegressionBaseline b = toy_baseline();
  const RegressionReport r = compare_to_baseline(b, b.metrics, "csrd2-111111111111");
  EXPECT_NE(regression_table(r).find("the dataset changed"), std::string::npos);
}

TEST(Regression, FileRoundTripAndUpdateHistory) {
  const auto path = std::filesystem::temp_directory_path() / "csrd_regression_roundtrip.json";
  RegressionBaseline b = toy_baseline();
  b.set = {"splits.train=0", "splits.test=4"};
  b.seed = 11;
  b.submissions = {{"mine", "out/my_pred.json"}};
  write_baseline(path, b);
  RegressionBaseline back = read_baseline(path);
  EXPECT_EQ(back.submissions, b.submissions);
  EXPECT_EQ(bench_request_of(back).user_predictions.at("mine"), "out/my_pred.json");
  EXPECT_EQ(back.name, "toy");
  EXPECT_EQ(back.set, b.set);
  ASSERT_TRUE(back.seed.has_value());
  EXPECT_EQ(*back.seed, 11u);
  EXPECT_EQ(back.tolerances, b.tolerances);
  EXPECT_DOUBLE_EQ(back.metrics["bevsee"]["F1"], 50.0);
  EXPECT_TRUE(std::isnan(back.metrics["bevsee"]["GeoSim"]));

  MethodMetrics m = b.metrics;
  m["bevsee"]["F1"] = 55.0;
  m["bevsee"]["Recall"] = 60.0;  // a new metric gets its default tolerance
  update_baseline(back, m, "csrd2-222222222222", "pipeline change X", "2026-12-14");
  write_baseline(path, back);
  const RegressionBaseline updated = read_baseline(path);
  EXPECT_DOUBLE_EQ(updated.metrics.at("bevsee").at("F1"), 55.0);
  EXPECT_DOUBLE_EQ(updated.tolerances.at("Recall"), default_tolerance("Recall"));
  EXPECT_EQ(updated.dataset_id, "csrd2-222222222222");
  ASSERT_EQ(updated.history.size(), 1u);
  EXPECT_EQ(updated.history[0]["reason"], "pipeline change X");
  EXPECT_EQ(updated.history[0]["changed"][0], "bevsee F1 50.000 -> 55.000");
  EXPECT_THROW(update_baseline(back, m, "x", "", "2026-12-14"), InputError);
  std::filesystem::remove(path);
}

TEST(Regression, BrokenBaselineNamesFileAndField) {
  const auto path = std::filesystem::temp_directory_path() / "csrd_regression_broken.json";
  RegressionBaseline b = toy_baseline();
  write_baseline(path, b);
  Json j = read_json_file(path);
  j["tolerances"]["F1"] = -1;
  write_json_atomic(path, j);
  try {
    read_baseline(path);
    FAIL() << "negative tolerance accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path.string()), std::string::npos) << what;
    EXPECT_NE(what.find("/tolerances/F1"), std::string::npos) << what;
  }
  j = read_json_file(path);
  j["tolerances"]["F1"] = 2.5;
  j["benchmark"]["frames"] = 3;
  write_json_atomic(path, j);
  EXPECT_THROW(read_baseline(path), InputError);
  EXPECT_THROW(read_baseline(path.string() + ".missing"), InputError);
  std::filesystem::remove(path);
}

TEST(Regression, DefaultTolerancesByUnit) {
  EXPECT_DOUBLE_EQ(default_tolerance("Cam.Pos.Avg"), 0.25);
  EXPECT_DOUBLE_EQ(default_tolerance("Match.Sub.Pos.Avg"), 0.25);
  EXPECT_DOUBLE_EQ(default_tolerance("Sub.Ori.Avg"), 2.0);
  EXPECT_DOUBLE_EQ(default_tolerance("GeoSim"), 1.5);
  EXPECT_DOUBLE_EQ(default_tolerance("Cam.Pos@1"), 2.5);
}

}  // namespace
}  // namespace csrd
