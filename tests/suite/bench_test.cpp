// `csrd bench` end to end on a tiny dataset: every report file, the paper rows beside
// the measured ones, a second run served from the cache with the same numbers, a user
// submission scored like the method that made it, and bad requests failing up front.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>

#include "core/annotation.h"
#include "core/dataset_manifest.h"
#include "core/detections.h"
#include "core/error.h"
#include "core/json_io.h"
#include "eval/ego_truth.h"
#include "suite/bench.h"
#include "suite/bench_report.h"
#include "suite_scratch.h"

namespace csrd {
namespace {
namespace fs = std::filesystem;

const fs::path& scratch() { return testing::suite_scratch(); }

BenchRequest tiny_request(const std::string& out) {
  BenchRequest r;
  r.preset = "csrd2";
  r.set = {"splits.train=0",
           "splits.test=3",
           "image.width=256",
           "image.height=192",
           "image.samples_per_pixel=1",
           "people.walkers_max=8"};
  r.methods = {"bevsee", "csrd-consensus"};
  r.out = scratch() / out;
  r.cache = scratch() / "cache";
  r.figure_frames = 1;
  r.quiet = true;
  return r;
}

const BenchResult& first_run() {
  static const BenchResult result = run_bench(tiny_request("run1"));
  return result;
}

TEST(Bench, WritesTheWholeReport) {
  const BenchResult& r = first_run();
  ASSERT_EQ(r.methods.size(), 2u);
  EXPECT_EQ(r.board, "csrd2");
  for (const auto& f : {r.leaderboard_markdown, r.leaderboard_csv, r.report_html, r.bench_json})
    EXPECT_TRUE(fs::exists(f)) << f;
  for (const auto& m : r.methods) {
    EXPECT_TRUE(fs::exists(m.metrics_file)) << m.name;
    EXPECT_TRUE(fs::exists(m.metrics_file.parent_path() / "curves_position.png")) << m.name;
    EXPECT_EQ(m.result.frames_expected, 3);
  }
  // Paper rows and this run's measured rows, apart, with the dataset id in the source.
  const std::string& md = r.leaderboard_text;
  const size_t paper = md.find("## Paper"), measured = md.find("## Measured by csrd");
  ASSERT_NE(paper, std::string::npos);
  ASSERT_NE(measured, std::string::npos);
  EXPECT_LT(paper, measured);
  EXPECT_NE(md.find("| bevsee |", measured), std::string::npos);
  EXPECT_NE(md.find("| csrd-consensus |", measured), std::string::npos);
  EXPECT_NE(md.find(r.dataset_id, measured), std::string::npos);
  // The committed board's measured rows (another dataset) are not carried over.
  EXPECT_EQ(md.find("oracle-ids", measured), std::string::npos);

  const std::string html = read_file_bytes(r.report_html);
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(html.find("</html>"), std::string::npos);
  EXPECT_NE(html.find("<table class=\"board sortable paper\">"), std::string::npos);
  EXPECT_NE(html.find("<table class=\"board sortable measured\">"), std::string::npos);
  EXPECT_EQ(html.find("src=\"/"), std::string::npos);  // nothing outside the file
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);
  // Every template key was filled.
  for (const char* key : {"@DATA@", "@LIBRARIES@", "@TITLE@", "@LEADERBOARD@"})
    EXPECT_EQ(html.find(key), std::string::npos) << key;
  // The embedded data is the evaluation's.
  const std::string open_tag = "<script type=\"application/json\" id=\"csrd-data\">";
  const size_t from = html.find(open_tag);
  ASSERT_NE(from, std::string::npos);
  const size_t to = html.find("</script>", from);
  const Json data =
      parse_json_text(html.substr(from + open_tag.size(), to - from - open_tag.size()), "report");
  EXPECT_EQ(data["methods"], Json({"bevsee", "csrd-consensus"}));
  for (const MethodOutcome& m : r.methods) {
    const Json& frames = data["frames"][m.name];
    ASSERT_EQ(frames["frame"].size(), m.result.frames.size()) << m.name;
    for (size_t i = 0; i < m.result.frames.size(); ++i)
      EXPECT_EQ(frames["frame"][i], m.result.frames[i].frame);
  }
  EXPECT_EQ(data["curves"].size(), 2u * 3u * 2u);  // methods x item kinds x (position, orientation)
  EXPECT_EQ(data["sheets"].size(), 1u);            // figure_frames
  EXPECT_EQ(data["sheets"].begin()->get<std::string>().rfind("data:image/jpeg;base64,", 0), 0u);
  // Each BEV's truth is the annotation's, in the reference view's ego frame (to the cm).
  ASSERT_FALSE(data["bev"].empty());
  for (const auto& [frame, entry] : data["bev"].items()) {
    const FrameAnnotation ann =
        read_frame_annotation(frame_annotation_path(r.dataset_dir, std::stoi(frame)));
    for (const auto& [ref, truth] : entry["truth"].items()) {
      const EgoTruth t = ego_truth(ann, std::stoi(ref));
      ASSERT_EQ(truth["cameras"].size(), t.cameras.size() + 1) << frame;
      ASSERT_EQ(truth["subjects"].size(), t.subjects.size()) << frame;
      for (size_t k = 0; k < t.subjects.size(); ++k) {
        EXPECT_EQ(truth["subjects"][k][0], t.subjects[k].id);
        EXPECT_NEAR(truth["subjects"][k][1].get<double>(), t.subjects[k].pose.position.x(), 0.006);
        EXPECT_NEAR(truth["subjects"][k][2].get<double>(), t.subjects[k].pose.position.y(), 0.006);
      }
    }
    for (const auto& [method, m] : entry["methods"].items()) {
      for (const auto& match : m["matches"]) {  // [predicted index, true id, error]
        EXPECT_LT(match[0].get<size_t>(), m["subjects"].size()) << frame << " " << method;
        EXPECT_GT(match[1].get<int>(), 0);
      }
      for (const auto& a : m["detections"])  // [view, detection index, predicted subject]
        EXPECT_LT(a[2].get<size_t>(), m["subjects"].size()) << frame << " " << method;
    }
  }
  // The drill-down frames' first-person views carry the evaluated detections and their ids.
  const DetectionSet detections = read_detections(r.detections);
  const DetectionIdSet ids = read_detection_ids(r.detection_ids);
  ASSERT_FALSE(data["views"].empty());
  for (const auto& [frame, list] : data["views"].items()) {
    EXPECT_TRUE(data["bev"].contains(frame));
    for (const auto& v : list) {
      const int view = v["view"].get<int>();
      const ViewDetections* vd = detections.find_frame(std::stoi(frame))->find_view(view);
      ASSERT_NE(vd, nullptr);
      ASSERT_EQ(v["detections"].size(), vd->detections.size());
      for (size_t i = 0; i < vd->detections.size(); ++i) {
        EXPECT_NEAR(v["detections"][i][0].get<double>(), vd->detections[i].bbox[0], 0.006);
        EXPECT_EQ(v["detections"][i][5].get<int>(),
                  ids.find_frame(std::stoi(frame))->id_of(view, static_cast<int>(i)));
      }
      EXPECT_EQ(v["url"].get<std::string>().rfind("data:image/jpeg;base64,", 0), 0u);
    }
  }

  const Json bench = read_json_file(r.bench_json);
  EXPECT_EQ(bench["dataset_id"], r.dataset_id);
  EXPECT_EQ(bench["stages"].size(), r.stages.size());
}

TEST(Bench, SecondRunIsServedFromTheCacheWithTheSameNumbers) {
  const BenchResult& a = first_run();
  const BenchResult b = run_bench(tiny_request("run2"));
  EXPECT_EQ(a.dataset_id, b.dataset_id);
  for (const auto& s : b.stages) {
    if (s.stage == "dataset" || s.stage == "detect" || s.stage == "register") {
      EXPECT_TRUE(s.cached) << s.stage;
    }
  }
  ASSERT_EQ(a.methods.size(), b.methods.size());
  for (size_t i = 0; i < a.methods.size(); ++i)
    EXPECT_EQ(dump_json(a.methods[i].metrics["metrics"]),
              dump_json(b.methods[i].metrics["metrics"]))
        << a.methods[i].name;
  EXPECT_EQ(read_file_bytes(a.leaderboard_csv), read_file_bytes(b.leaderboard_csv));
}

// --split all scores every frame (the tiny dataset has test frames only, so the numbers
// are the test split's).
// A dataset holding some frames of another (a --frame-range or a shard) has the same id;
// its stages must not be served from the other's cache.
TEST(Bench, AFrameSubsetOfACachedDatasetIsNotServedItsStages) {
  const BenchResult& full = first_run();
  const fs::path subset = scratch() / "subset_dataset";
  fs::remove_all(subset);
  fs::copy(full.dataset_dir, subset, fs::copy_options::recursive);
  Json manifest = read_json_file(subset / "dataset.json");
  ASSERT_EQ(manifest["frames"].size(), 3u);
  manifest["frames"].erase(2);
  manifest["complete"] = false;
  write_json_atomic(subset / "dataset.json", manifest);
  BenchRequest r = tiny_request("run_subset");
  r.dataset = subset;
  const BenchResult sub = run_bench(r);
  EXPECT_EQ(sub.dataset_id, full.dataset_id);
  ASSERT_EQ(sub.methods.size(), 2u);
  for (const auto& m : sub.methods) EXPECT_EQ(m.result.frames_expected, 2) << m.name;
  EXPECT_NE(sub.detections, full.detections);
}

TEST(Bench, SplitAllScoresEveryFrame) {
  const BenchResult& a = first_run();
  BenchRequest r = tiny_request("run_all");
  r.split = Split::all();
  const BenchResult b = run_bench(r);
  ASSERT_EQ(b.methods.size(), a.methods.size());
  EXPECT_EQ(b.methods[0].result.frames_expected, 3);
  EXPECT_EQ(b.methods[0].result.split, "all");
  EXPECT_EQ(dump_json(a.methods[0].metrics["metrics"]), dump_json(b.methods[0].metrics["metrics"]));
}

TEST(Bench, UserSubmissionIsScoredLikeTheMethodThatMadeIt) {
  const BenchResult& a = first_run();
  BenchRequest r = tiny_request("run3");
  r.methods = {};
  r.user_predictions = {{"mine", a.methods[0].predictions}};
  const BenchResult b = run_bench(r);
  ASSERT_EQ(b.methods.size(), 1u);
  EXPECT_TRUE(b.methods[0].user);
  EXPECT_EQ(dump_json(a.methods[0].metrics["metrics"]), dump_json(b.methods[0].metrics["metrics"]));
  EXPECT_NE(b.leaderboard_text.find("| mine |"), std::string::npos);
}

TEST(Bench, BadRequestsFailBeforeAnyStage) {
  BenchRequest r = tiny_request("bad");
  r.methods = {"no-such-method"};
  EXPECT_THROW(run_bench(r), InputError);
  r = tiny_request("bad");
  r.user_predictions = {{"bevsee", "x.json"}};
  EXPECT_THROW(run_bench(r), InputError);  // clashes with a bundled method
  r.methods = {};
  r.user_predictions = {{"mine", scratch() / "missing.json"}};
  EXPECT_THROW(run_bench(r), InputError);
  r = tiny_request("bad");
  r.detector = "nope";
  EXPECT_THROW(run_bench(r), InputError);
  EXPECT_FALSE(fs::exists(scratch() / "bad"));

  // A submission that fails validation is reported with its file, before registration.
  const fs::path broken = scratch() / "broken_pred.json";
  write_file_atomic(broken, "{\"format\": \"csrd-predictions\", \"frames\": [");
  r = tiny_request("bad");
  r.user_predictions = {{"mine", broken}};
  try {
    run_bench(r);
    FAIL() << "broken submission accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(broken.string()), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(scratch() / "bad" / "report.html"));
}

TEST(BenchReport, HtmlEscapesAndEncodes) {
  EXPECT_EQ(html_escape("a<b & \"c\">"), "a&lt;b &amp; &quot;c&quot;&gt;");
  EXPECT_EQ(data_uri("abc", "image/png"), "data:image/png;base64,YWJj");
  EXPECT_EQ(data_uri("ab", "image/jpeg"), "data:image/jpeg;base64,YWI=");
  EXPECT_EQ(data_uri("", "image/png"), "data:image/png;base64,");
}

TEST(Bench, NamedFileParsing) {
  const auto [name, file] = parse_named_file("mine=/tmp/p.json", "--pred");
  EXPECT_EQ(name, "mine");
  EXPECT_EQ(file, fs::path("/tmp/p.json"));
  EXPECT_THROW(parse_named_file("mine", "--pred"), InputError);
  EXPECT_THROW(parse_named_file("=x", "--pred"), InputError);
}

}  // namespace
}  // namespace csrd
