// Regression baselines: the comparison's direction and tolerance rules, the file round
// trip (format 2, and reading format 1) with its history, the inputs diagnosis before
// the table, and the errors a broken baseline gives.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/atomic_file.h"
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

BenchFingerprints toy_fingerprints() {
  BenchFingerprints f;
  f.dataset = "dataset-sha";
  f.detections = "detections-sha";
  f.detection_ids = "ids-sha";
  f.predictions = {{"bevsee", "p-bevsee"}};
  f.machine = "x86-64 avx512";
  f.version = "0.1.0";
  f.build = "build-a";
  return f;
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

  BaselineMeasurement m;
  m.dataset_id = "csrd2-222222222222";
  m.metrics = b.metrics;
  m.metrics["bevsee"]["F1"] = 55.0;
  m.metrics["bevsee"]["Recall"] = 60.0;  // a new metric gets a tolerance too
  m.spreads["bevsee"] = {{"F1", 3.0}, {"Cam.Pos.Avg", 0.01}};
  m.fingerprints = toy_fingerprints();
  update_baseline(back, m, "pipeline change X", "2026-12-14");
  write_baseline(path, back);
  const RegressionBaseline updated = read_baseline(path);
  EXPECT_DOUBLE_EQ(updated.metrics.at("bevsee").at("F1"), 55.0);
  // k x spread, the floor where the spread is below it or unknown; the flat map is gone.
  const ToleranceRule rule;
  ASSERT_TRUE(updated.tolerance_rule.has_value());
  EXPECT_DOUBLE_EQ(updated.tolerance_rule->k, rule.k);
  const auto& tol = updated.method_tolerances.at("bevsee");
  EXPECT_DOUBLE_EQ(tol.at("F1"), rule.k * 3.0);
  EXPECT_DOUBLE_EQ(tol.at("Cam.Pos.Avg"), rule.floor_m);
  EXPECT_DOUBLE_EQ(tol.at("Recall"), rule.floor_points);
  EXPECT_DOUBLE_EQ(tol.at("GeoSim"), rule.floor_points);
  EXPECT_TRUE(updated.tolerances.empty());
  EXPECT_EQ(updated.dataset_id, "csrd2-222222222222");
  ASSERT_TRUE(updated.fingerprints.has_value());
  EXPECT_EQ(updated.fingerprints->dataset, toy_fingerprints().dataset);
  ASSERT_EQ(updated.history.size(), 1u);
  EXPECT_EQ(updated.history[0]["reason"], "pipeline change X");
  EXPECT_EQ(updated.history[0]["machine"], toy_fingerprints().machine);
  EXPECT_EQ(updated.history[0]["changed"][0], "bevsee F1 50.000 -> 55.000");
  bool rule_change_recorded = false;
  for (const auto& line : updated.history[0]["changed"])
    rule_change_recorded |= line.get<std::string>().rfind("tolerances:", 0) == 0;
  EXPECT_TRUE(rule_change_recorded);
  EXPECT_THROW(update_baseline(back, m, "", "2026-12-14"), InputError);
  std::filesystem::remove(path);
}

TEST(Regression, FormatVersion2RoundTrip) {
  const auto path = std::filesystem::temp_directory_path() / "csrd_regression_v2.json";
  RegressionBaseline b = toy_baseline();
  b.tolerances = {{"Sub.Pos@1", 4.0}};  // for every method, beside the per-method ones
  b.method_tolerances["bevsee"] = {{"Cam.Pos.Avg", 0.9}, {"F1", 6.5}};
  ToleranceRule rule;
  rule.k = 3;
  rule.resamples = 50;
  rule.seed = 9;
  rule.floor_m = 0.1;
  b.tolerance_rule = rule;
  b.fingerprints = toy_fingerprints();
  write_baseline(path, b);
  const Json j = read_json_file(path);
  EXPECT_EQ(j["format_version"], 2);
  EXPECT_EQ(j["tolerance_rule"]["kind"], "bootstrap");
  EXPECT_DOUBLE_EQ(j["tolerances"]["bevsee"]["F1"].get<double>(), 6.5);
  EXPECT_EQ(j["fingerprints"]["predictions"]["bevsee"], "p-bevsee");
  const RegressionBaseline back = read_baseline(path);
  EXPECT_EQ(back.tolerances, b.tolerances);
  EXPECT_EQ(back.method_tolerances, b.method_tolerances);
  ASSERT_TRUE(back.tolerance_rule.has_value());
  EXPECT_DOUBLE_EQ(back.tolerance_rule->k, 3.0);
  EXPECT_EQ(back.tolerance_rule->resamples, 50);
  EXPECT_EQ(back.tolerance_rule->seed, 9u);
  EXPECT_DOUBLE_EQ(back.tolerance_rule->floor_m, 0.1);
  EXPECT_DOUBLE_EQ(back.tolerance_rule->floor_deg, ToleranceRule{}.floor_deg);
  ASSERT_TRUE(back.fingerprints.has_value());
  EXPECT_EQ(back.fingerprints->predictions, b.fingerprints->predictions);
  EXPECT_EQ(back.fingerprints->machine, b.fingerprints->machine);
  // The method's own tolerance first, then the one for every method, else unchecked.
  EXPECT_DOUBLE_EQ(*tolerance_for(back, "bevsee", "F1"), 6.5);
  EXPECT_DOUBLE_EQ(*tolerance_for(back, "bevsee", "Sub.Pos@1"), 4.0);
  EXPECT_FALSE(tolerance_for(back, "bevsee", "GeoSim").has_value());
  const RegressionReport r = compare_to_baseline(back, back.metrics, back.dataset_id);
  EXPECT_EQ(r.changes.size(), 3u);  // Cam.Pos.Avg, F1, Sub.Pos@1
  // A later update keeps the file's own rule.
  RegressionBaseline again = back;
  BaselineMeasurement m;
  m.dataset_id = back.dataset_id;
  m.metrics = back.metrics;
  m.spreads["bevsee"] = {{"F1", 1.0}};
  update_baseline(again, m, "same", "2026-12-15");
  EXPECT_DOUBLE_EQ(again.method_tolerances.at("bevsee").at("F1"), 3.0);
  EXPECT_DOUBLE_EQ(again.method_tolerances.at("bevsee").at("Cam.Pos.Avg"), 0.1);
  std::filesystem::remove(path);
}

// A file as csrd wrote them before fingerprints: format 1, one flat tolerance map.
constexpr const char* kVersion1 = R"({
 "format": "csrd-regression-baseline", "format_version": 1,
 "name": "old", "description": "format 1",
 "benchmark": {"preset": "csrd2", "set": ["splits.train=0"], "detector": "pifpaf",
               "methods": ["bevsee", "csrd-ray"], "split": "test"},
 "tolerances": {"Cam.Pos.Avg": 0.25, "F1": 2.5},
 "dataset_id": "csrd2-d1d4bcaa69c9",
 "metrics": {"bevsee": {"Cam.Pos.Avg": 6.25, "F1": 38.1},
             "csrd-ray": {"Cam.Pos.Avg": 0.9, "F1": null}},
 "history": [{"date": "2026-12-14", "reason": "initial baseline", "dataset_id": "csrd2-d1d4bcaa69c9",
              "changed": []}]
})";

TEST(Regression, ReadsFormatVersion1) {
  const auto path = std::filesystem::temp_directory_path() / "csrd_regression_v1.json";
  write_file_atomic(path, kVersion1);
  const RegressionBaseline b = read_baseline(path);
  EXPECT_EQ(b.tolerances, (std::map<std::string, double>{{"Cam.Pos.Avg", 0.25}, {"F1", 2.5}}));
  EXPECT_TRUE(b.method_tolerances.empty());
  EXPECT_FALSE(b.tolerance_rule.has_value());
  EXPECT_FALSE(b.fingerprints.has_value());
  EXPECT_DOUBLE_EQ(*tolerance_for(b, "csrd-ray", "Cam.Pos.Avg"), 0.25);
  EXPECT_TRUE(std::isnan(b.metrics.at("csrd-ray").at("F1")));
  EXPECT_EQ(b.history.size(), 1u);

  // Its check still runs, and says why it cannot tell data from code.
  MethodMetrics m = b.metrics;
  m["bevsee"]["Cam.Pos.Avg"] = 7.0;
  const BenchFingerprints now = toy_fingerprints();
  const RegressionReport r = compare_to_baseline(b, m, b.dataset_id, &now);
  ASSERT_TRUE(r.inputs.has_value());
  EXPECT_EQ(r.inputs->stage, DifferingStage::kUnknown);
  const std::string table = regression_table(r);
  EXPECT_EQ(table.find("inputs unknown: the baseline has no fingerprints"), 0u) << table;
  EXPECT_NE(table.find("REGRESSION: 1 worse"), std::string::npos) << table;

  // Format 1 has no per-method objects; a future format is refused by name.
  Json j = read_json_file(path);
  j["tolerances"]["bevsee"] = {{"F1", 3.0}};
  write_json_atomic(path, j);
  EXPECT_THROW(read_baseline(path), InputError);
  j = read_json_file(path);
  j["format_version"] = 3;
  write_json_atomic(path, j);
  try {
    read_baseline(path);
    FAIL() << "format_version 3 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/format_version"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

TEST(Regression, ReadsTheCommittedBaselines) {
  // CSRD_TEST_DATA_DIR is <source>/tests/data (it need not exist).
  const std::filesystem::path dir =
      std::filesystem::path(CSRD_TEST_DATA_DIR).parent_path().parent_path() / "baselines";
  int read = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    const RegressionBaseline b = read_baseline(entry.path());
    EXPECT_FALSE(b.metrics.empty()) << entry.path();
    for (const auto& [method, values] : b.metrics)
      for (const auto& [metric, _] : values)
        EXPECT_TRUE(tolerance_for(b, method, metric).has_value()) << method << " " << metric;
    ++read;
  }
  EXPECT_GE(read, 2);
}

TEST(Regression, InputsDiagnosisComesFirstWhenAMetricMoved) {
  RegressionBaseline b = toy_baseline();
  b.fingerprints = toy_fingerprints();
  BenchFingerprints now = toy_fingerprints();
  now.dataset = "another";
  now.machine = "x86-64 avx2";
  // Nothing moved: nothing to explain.
  EXPECT_EQ(
      regression_table(compare_to_baseline(b, b.metrics, b.dataset_id, &now)).find("inputs differ"),
      std::string::npos);
  MethodMetrics m = b.metrics;
  m["bevsee"]["F1"] = 40.0;
  const std::string table = regression_table(compare_to_baseline(b, m, b.dataset_id, &now));
  EXPECT_EQ(table.find("inputs differ: dataset files differ from the baseline's (baseline "
                       "recorded on x86-64 avx512, this machine x86-64 avx2)"),
            0u)
      << table;
  EXPECT_LT(table.find("inputs differ"), table.find("WORSE"));
}

TEST(Regression, ToleranceRuleFloorsAndFile) {
  const ToleranceRule rule;
  EXPECT_DOUBLE_EQ(tolerance_floor(rule, "Match.Sub.Pos.Avg"), rule.floor_m);
  EXPECT_DOUBLE_EQ(tolerance_floor(rule, "Cam.Ori.Avg"), rule.floor_deg);
  EXPECT_DOUBLE_EQ(tolerance_floor(rule, "Cam.Pos@1"), rule.floor_points);
  EXPECT_DOUBLE_EQ(tolerance_floor(rule, "GeoSim"), rule.floor_points);
  EXPECT_THROW(tolerance_floor(rule, "Cam.Pos.Median"), InputError);
  EXPECT_DOUBLE_EQ(tolerance_from_spread(rule, "Cam.Pos.Avg", 0.4), rule.k * 0.4);
  EXPECT_DOUBLE_EQ(tolerance_from_spread(rule, "Cam.Pos.Avg", 0.0), rule.floor_m);
  EXPECT_DOUBLE_EQ(tolerance_from_spread(rule, "Sub.Ori.Avg", std::nan("")), rule.floor_deg);
  EXPECT_DOUBLE_EQ(tolerance_from_spread(rule, "F1", 0.1), rule.floor_points);
  EXPECT_GE(tolerance_from_spread(rule, "F1", 1.23456789), rule.k * 1.23456789);  // rounded up

  const Json j = tolerance_rule_json(rule);
  const ToleranceRule back = read_tolerance_rule(JsonView(j, "b.json", "/tolerance_rule"));
  EXPECT_DOUBLE_EQ(back.k, rule.k);
  EXPECT_EQ(back.resamples, rule.resamples);
  EXPECT_EQ(back.seed, rule.seed);
  EXPECT_DOUBLE_EQ(back.floor_points, rule.floor_points);
  for (const auto& [field, value] : std::vector<std::pair<std::string, Json>>{
           {"kind", "fixed"}, {"k", 0}, {"resamples", 1}, {"extra", 1}}) {
    Json bad = j;
    bad[field] = value;
    try {
      read_tolerance_rule(JsonView(bad, "b.json", "/tolerance_rule"));
      ADD_FAILURE() << field << " accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("/tolerance_rule/" + field), std::string::npos)
          << e.what();
    }
  }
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

}  // namespace
}  // namespace csrd
