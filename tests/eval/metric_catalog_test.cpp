// The metric catalog is the one list of metric names, units and directions: every
// number flat_metrics reports is in it, in its order, and names from files are checked.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "core/error.h"
#include "core/generated_blocks.h"
#include "core/json_io.h"
#include "eval/leaderboard.h"
#include "eval/metric_catalog.h"
#include "eval/metrics_report.h"

namespace csrd {
namespace {

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

TEST(MetricCatalog, FlatMetricsAreTheCatalogInOrder) {
  EvalResult all;
  all.protocol = Protocol::kAll;
  const MetricList m = flat_metrics(all);
  const std::vector<MetricInfo>& c = metric_catalog();
  ASSERT_EQ(m.size(), c.size());
  for (size_t i = 0; i < m.size(); ++i) EXPECT_EQ(m[i].first, c[i].name) << "position " << i;
  // One protocol reports a subset, still from the catalog.
  EvalResult id;
  id.protocol = Protocol::kId;
  for (const auto& [name, value] : flat_metrics(id)) EXPECT_NE(find_metric(name), nullptr) << name;
  EXPECT_LT(flat_metrics(id).size(), c.size());
}

TEST(MetricCatalog, ErrorsAreLowerIsBetterWithTheirUnit) {
  int averages = 0;
  for (const MetricInfo& info : metric_catalog()) {
    EXPECT_FALSE(info.description.empty()) << info.name;
    EXPECT_TRUE(info.source == "csrd" || info.source.rfind("paper Table ", 0) == 0) << info.name;
    if (ends_with(info.name, "Pos.Avg")) {
      ++averages;
      EXPECT_EQ(info.unit, MetricUnit::kMeters) << info.name;
      EXPECT_TRUE(info.lower_is_better) << info.name;
    } else if (ends_with(info.name, "Ori.Avg")) {
      ++averages;
      EXPECT_EQ(info.unit, MetricUnit::kDegrees) << info.name;
      EXPECT_TRUE(info.lower_is_better) << info.name;
    } else {
      EXPECT_EQ(info.unit, MetricUnit::kPercent) << info.name;
      EXPECT_FALSE(info.lower_is_better) << info.name;
    }
  }
  EXPECT_EQ(averages, 6);  // Cam, Sub, Match.Sub x (Pos, Ori)
  EXPECT_TRUE(lower_is_better("Cam.Pos.Avg"));
  EXPECT_FALSE(lower_is_better("F1"));
  // The paper's columns are where the paper has them.
  EXPECT_EQ(find_metric("Cam.Ori@10")->source, "paper Table 1");
  EXPECT_EQ(find_metric("Sub.Pos@1")->source, "paper Table 2");
  EXPECT_EQ(find_metric("F1")->source, "paper Table 3");
}

TEST(MetricCatalog, UnknownNamesAreRefusedNamingFileAndField) {
  EXPECT_EQ(find_metric("Cam.Pos.Median"), nullptr);
  try {
    require_metric("Cam.Pos.Median", "board.json", "--sort");
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("board.json"), std::string::npos) << what;
    EXPECT_NE(what.find("--sort"), std::string::npos) << what;
    EXPECT_NE(what.find("Cam.Pos.Median"), std::string::npos) << what;
    EXPECT_NE(what.find("GeoSim"), std::string::npos) << what;  // lists the known names
  }
  Json board = {{"format", "csrd-leaderboard"},
                {"board", "t"},
                {"title", "T"},
                {"columns", {"Cam.Pos.Avg", "Cam.Pos.Mean"}},
                {"rows", Json::array()}};
  try {
    leaderboard_from_json(board, "t.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("t.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("/columns/1"), std::string::npos) << e.what();
  }
  board["columns"] = {"Cam.Pos.Avg"};
  board["rows"] = {{{"kind", "paper"},
                    {"method", "m"},
                    {"source", "s"},
                    {"dataset", "d"},
                    {"metrics", {{"Cam.Pos.Avg", 1.0}, {"CamPosAvg", 2.0}}}}};
  EXPECT_THROW(leaderboard_from_json(board, "t.json"), InputError);
  board["rows"][0]["metrics"].erase("CamPosAvg");
  EXPECT_EQ(leaderboard_from_json(board, "t.json").rows.at(0).metrics.at("Cam.Pos.Avg"), 1.0);
}

TEST(MetricCatalog, MarkdownListsEveryMetric) {
  const std::string md = metric_catalog_markdown();
  for (const MetricInfo& info : metric_catalog())
    EXPECT_NE(md.find("| `" + info.name + "` |"), std::string::npos) << info.name;
}

// eval/README.md carries `csrd metrics` between its markers; this keeps it current.
TEST(MetricCatalog, EvalReadmeTableIsTheCatalog) {
  const std::filesystem::path readme =
      std::filesystem::path(CSRD_TEST_DATA_DIR).parent_path().parent_path() / "eval/README.md";
  const std::string text = read_file_bytes(readme);
  ASSERT_NE(text.find("<!-- csrd metrics -->"), std::string::npos) << readme;
  EXPECT_EQ(paste_metric_catalog(text, readme.string()), text)
      << readme << " is stale: run `csrd metrics --paste-into eval/README.md`";
}

}  // namespace
}  // namespace csrd
