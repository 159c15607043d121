// Leaderboards: paper rows from the reference layout, sorting, measured rows; plots
// write readable PNGs.
#include <gtest/gtest.h>

#include <sstream>

#include "core/error.h"
#include "eval/leaderboard.h"
#include "eval/metrics_report.h"
#include "eval/plots.h"
#include "tests/eval/eval_fixtures.h"

namespace csrd {
namespace {

// Width and height from a PNG's IHDR chunk; {0, 0} when not a PNG.
std::pair<int, int> png_size(const std::filesystem::path& p) {
  const std::string b = read_file_bytes(p);
  if (b.size() < 24 || b.compare(1, 3, "PNG") != 0) return {0, 0};
  auto be32 = [&](size_t o) {
    return (uint8_t(b[o]) << 24) | (uint8_t(b[o + 1]) << 16) | (uint8_t(b[o + 2]) << 8) |
           uint8_t(b[o + 3]);
  };
  return {int(be32(16)), int(be32(20))};
}

LeaderboardView sorted_by(const std::string& metric) {
  LeaderboardView v;
  v.sort_metric = metric;
  return v;
}

// The layout of paper-results.json, with made-up numbers.
Json reference() {
  return Json::parse(R"({
    "source": "test source.",
    "camera_registration_csrd2": {"table": "Table 1", "columns": ["Cam.Pos.Avg", "Cam.Pos@1"],
      "rows": {"A": [2.0, 40.0], "B": [1.0, 60.0], "C": [3.0, null]}},
    "subject_registration_csrd2": {"table": "Table 2", "columns": ["Sub.Pos.Avg"],
      "rows": {"A": [0.5]}},
    "association_csrd2": {"table": "Table 3", "columns": ["F1"], "rows": {"D": [80.0]}}
  })");
}

TEST(Leaderboard, PaperRowsMergeByMethodAndSortBestFirst) {
  const Leaderboard b = leaderboard_from_paper_results(reference(), "csrd2");
  EXPECT_EQ(b.columns, (std::vector<std::string>{"Cam.Pos.Avg", "Cam.Pos@1", "Sub.Pos.Avg", "F1"}));
  ASSERT_EQ(b.rows.size(), 4u);
  EXPECT_EQ(b.rows[0].method, "A");
  EXPECT_EQ(b.rows[0].source, "paper Table 1, Table 2, original CSRD");
  EXPECT_EQ(b.rows[0].kind, "paper");
  const std::string md = leaderboard_markdown(b, sorted_by("Cam.Pos.Avg"));  // lower first
  EXPECT_LT(md.find("| B |"), md.find("| A |"));
  EXPECT_LT(md.find("| A |"), md.find("| C |"));
  EXPECT_LT(md.find("| C |"), md.find("| D |"));                            // no value: last
  const std::string md2 = leaderboard_markdown(b, sorted_by("Cam.Pos@1"));  // higher first
  EXPECT_LT(md2.find("| B |"), md2.find("| A |"));
  EXPECT_THROW(leaderboard_markdown(b, sorted_by("Nope")), InputError);
  EXPECT_NE(md.find("Measured by csrd"), std::string::npos);
  // Round trip through the file format.
  const auto dir = testing::temp_dir("board");
  write_leaderboard(dir / "b.json", b);
  EXPECT_EQ(to_json(read_leaderboard(dir / "b.json")), to_json(b));
}

TEST(Leaderboard, MeasuredRowsNameDatasetAndCommandAndStayApart) {
  Leaderboard b = leaderboard_from_paper_results(reference(), "csrd2");
  Json m = {{"format", "csrd-metrics"},
            {"method", "m"},
            {"dataset_id", "city-aaaaaaaaaaaa"},
            {"split", "test"},
            {"protocol", "all"},
            {"command", "csrd eval ..."},
            {"metrics", {{"Cam.Pos.Avg", 0.5}, {"Cam.Pos@1", 90.0}, {"F1", nullptr}}}};
  add_measured_row(b, m, "mine", "", "metrics.json");
  ASSERT_EQ(b.rows.size(), 5u);
  EXPECT_EQ(b.rows.back().kind, "measured");
  EXPECT_EQ(b.rows.back().dataset, "city-aaaaaaaaaaaa");
  EXPECT_EQ(b.rows.back().command, "csrd eval ...");
  m["metrics"]["Cam.Pos.Avg"] = 0.25;
  add_measured_row(b, m, "mine", "", "metrics.json");  // same method + dataset: replaced
  EXPECT_EQ(b.rows.size(), 5u);
  EXPECT_DOUBLE_EQ(b.rows.back().metrics.at("Cam.Pos.Avg"), 0.25);
  // The best Cam.Pos.Avg overall is measured, but it is listed in its own section.
  const std::string md = leaderboard_markdown(b, sorted_by("Cam.Pos.Avg"));
  EXPECT_LT(md.find("| B |"), md.find("Measured by csrd"));
  EXPECT_GT(md.find("| mine |"), md.find("Measured by csrd"));
  EXPECT_NE(md.find("`csrd eval ...`"), std::string::npos);
  const std::string csv = leaderboard_csv(b, {});
  EXPECT_NE(csv.find("measured,mine,"), std::string::npos);
  EXPECT_THROW(add_measured_row(b, Json::object(), "x", "", "bad.json"), InputError);
}

TEST(Leaderboard, ViewShowsOnlyTheChosenColumns) {
  const Leaderboard b = leaderboard_from_paper_results(reference(), "csrd2");
  LeaderboardView v;
  v.columns = {"F1", "Cam.Pos.Avg"};
  const std::string md = leaderboard_markdown(b, v);
  EXPECT_NE(md.find("| Method | Source | F1 | Cam.Pos.Avg |"), std::string::npos) << md;
  EXPECT_EQ(md.find("Cam.Pos@1"), std::string::npos);
  EXPECT_NE(md.find("| A | paper Table 1, Table 2, original CSRD | - | 2.00 |"), std::string::npos);
  const std::string csv = leaderboard_csv(b, v);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "kind,method,source,dataset,F1,Cam.Pos.Avg,command");
  v.columns = {"Nope"};
  EXPECT_THROW(leaderboard_markdown(b, v), InputError);
}

TEST(Leaderboard, SupersedeReplacesAMethodsRowsOnOtherDatasetsInPlace) {
  Leaderboard b = leaderboard_from_paper_results(reference(), "csrd2");
  auto metrics = [](const std::string& dataset, double pos) {
    return Json{{"format", "csrd-metrics"}, {"method", "m"},
                {"dataset_id", dataset},    {"split", "test"},
                {"protocol", "all"},        {"metrics", {{"Cam.Pos.Avg", pos}}}};
  };
  add_measured_row(b, metrics("old-1", 1.0), "mine", "", "m.json");
  add_measured_row(b, metrics("old-1", 2.0), "other", "", "m.json");
  add_measured_row(b, metrics("old-2", 3.0), "mine", "", "m.json");  // another dataset: kept
  ASSERT_EQ(b.rows.size(), 7u);
  add_measured_row(b, metrics("new", 0.5), "mine", "", "m.json", /*supersede=*/true);
  ASSERT_EQ(b.rows.size(), 6u);
  EXPECT_EQ(b.rows[4].method, "mine");  // the method keeps its place
  EXPECT_EQ(b.rows[4].dataset, "new");
  EXPECT_EQ(b.rows[5].method, "other");
  LeaderboardView v;
  v.table_only = true;
  v.columns = {"Cam.Pos.Avg"};
  v.dataset = "new";
  const std::string table = leaderboard_markdown(b, v);
  EXPECT_EQ(table.rfind("| Method | Source | Cam.Pos.Avg |", 0), 0u) << table;
  EXPECT_NE(table.find("| mine |"), std::string::npos);
  EXPECT_EQ(table.find("| other |"), std::string::npos);  // measured on old-1
  EXPECT_NE(table.find("| A |"), std::string::npos);      // paper rows first
}

TEST(Leaderboard, PastedTablesAreRegeneratedAndChecked) {
  const Leaderboard b = leaderboard_from_paper_results(reference(), "csrd2");
  auto load = [&](const std::string& name) {
    if (name != "test") throw InputError(name, "", "unknown board");
    return b;
  };
  const std::string doc =
      "intro\n<!-- csrd leaderboard --board test --columns F1 -->\nstale table\n"
      "<!-- end csrd leaderboard -->\noutro\n";
  const std::string pasted = paste_leaderboards(doc, "doc.md", load);
  EXPECT_EQ(pasted.find("stale table"), std::string::npos);
  EXPECT_NE(pasted.find("| Method | Source | F1 |\n"), std::string::npos) << pasted;
  EXPECT_NE(pasted.find("| D | paper Table 3, original CSRD | 80.00 |"), std::string::npos);
  EXPECT_EQ(pasted.substr(0, 6), "intro\n");
  EXPECT_EQ(pasted.substr(pasted.size() - 6), "outro\n");
  EXPECT_EQ(paste_leaderboards(pasted, "doc.md", load), pasted);  // a fixed point
  EXPECT_THROW(paste_leaderboards("<!-- csrd leaderboard --board test -->\nx\n", "d", load),
               InputError);  // no end marker
  EXPECT_THROW(paste_leaderboards("<!-- csrd leaderboard --bored test -->\n"
                                  "<!-- end csrd leaderboard -->",
                                  "d", load),
               InputError);
}

// The READMEs' measured tables are pasted from the committed boards
// (`csrd leaderboard --paste-into FILE`); this keeps them current.
TEST(Leaderboard, ReadmeTablesAreTheCommittedBoards) {
  const std::filesystem::path source =
      std::filesystem::path(CSRD_TEST_DATA_DIR).parent_path().parent_path();
  for (const char* doc : {"README.md", "pipeline/README.md"}) {
    const std::string text = read_file_bytes(source / doc);
    const std::string pasted = paste_leaderboards(text, doc, [](const std::string& board) {
      return read_leaderboard(leaderboard_path(board));
    });
    EXPECT_EQ(pasted, text) << doc << " is stale: run `csrd leaderboard --paste-into " << doc
                            << "`";
  }
}

// What `csrd bench` prints: the headline columns that fit a 120-character terminal.
TEST(Leaderboard, ConsoleTableFitsATerminal) {
  for (const char* name : {"csrd2", "csrd5"}) {
    const Leaderboard b = read_leaderboard(leaderboard_path(name));
    const std::string text = leaderboard_console(b);
    std::istringstream lines(text);
    int n = 0;
    for (std::string line; std::getline(lines, line); ++n)
      EXPECT_LE(line.size(), 120u) << name << ": " << line;
    EXPECT_GT(n, 5);
    const std::string header = text.substr(0, text.find('\n'));
    EXPECT_NE(header.find("Cam.Pos.Avg"), std::string::npos) << header;
    EXPECT_NE(header.find("F1"), std::string::npos) << header;
    EXPECT_EQ(header.find("Cam.Pos@0.5"), std::string::npos);  // not a headline column
    EXPECT_LE(leaderboard_console(b, 60).substr(0, 60).find('\n'), 60u);
  }
}

TEST(Leaderboard, CommittedBoardsHoldThePaperRows) {
  for (const char* name : {"csrd2", "csrd5"}) {
    const Leaderboard b = read_leaderboard(leaderboard_path(name));
    EXPECT_EQ(b.board, name);
    bool any_paper = false;
    for (const auto& r : b.rows) {
      any_paper |= r.kind == "paper";
      if (r.kind == "paper") {
        EXPECT_NE(r.source.find("original CSRD"), std::string::npos);
      }
    }
    EXPECT_TRUE(any_paper) << name;
  }
}

TEST(Plots, WriteFrameFiguresAndCurves) {
  const auto f = testing::make_frame(0, {{1, 0, 0, 0}, {2, 6, 1, 170}},
                                     {{1, 3, -2, 0}, {2, 3, 1, 90}, {3, 8, 3, -90}},
                                     {{1, {1, 2, 0}}, {2, {2, 3}}});
  FramePrediction p = testing::perfect_prediction(f);
  p.cameras[0].x += 0.5;
  p.subjects[0].y += 0.4;
  const EvalData d = testing::make_data({f}, testing::make_predictions({p}));
  const EvalResult r = evaluate(d, EvalOptions{});
  const auto dir = testing::temp_dir("plots");
  const auto files = write_frame_figures(d, r, 0, dir / "no_dataset", dir);
  ASSERT_EQ(files.size(), 4u);  // bev, 2 fpv, sheet
  for (const auto& png : files) EXPECT_GT(png_size(png).first, 100) << png;
  // The FPV of view 1 has the camera's size (grey canvas: no image in the dataset).
  EXPECT_EQ(png_size(dir / "fpv_0_view1.png"), std::make_pair(640, 480));
  const auto curves = write_accuracy_curves(r, dir);
  EXPECT_EQ(curves.size(), 3u);
  EXPECT_GT(png_size(dir / "curves_position.png").first, 100);
  EXPECT_THROW(write_frame_figures(d, r, 5, dir, dir), InputError);
}

}  // namespace
}  // namespace csrd
