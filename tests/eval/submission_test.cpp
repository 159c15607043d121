// Reading and validating submissions (eval/README.md) and detections (docs/detections.md):
// every malformed kind gets a clear error naming the frame and the field.
#include <gtest/gtest.h>

#include <fstream>

#include "core/detections.h"
#include "core/error.h"
#include "core/predictions.h"
#include "eval/evaluate_submission.h"
#include "eval/evaluation.h"
#include "tests/eval/eval_fixtures.h"

namespace csrd {
namespace {

using testing::Cam;

// Frames 3 and 4, views 1-3; view 1 has 2 detections, views 2 and 3 one each.
struct SubmissionFixture {
  std::vector<testing::FixtureFrame> frames;
  SubmissionFixture() {
    for (int f : {3, 4})
      frames.push_back(testing::make_frame(f, {{1, 0, 0, 0}, {2, 5, 0, 180}, {3, 2, 4, -90}},
                                           {{1, 2, 0, 0}, {2, 3, 1, 0}},
                                           {{1, {1, 2}}, {2, {1}}, {3, {2}}}));
  }
  Json good_json() const {
    std::vector<FramePrediction> p;
    for (const auto& f : frames) p.push_back(testing::perfect_prediction(f));
    return to_json(testing::make_predictions(p));
  }
};

// Parses and validates `j`; returns the error text ("" when it is valid).
std::string error_of(const SubmissionFixture& s, const Json& j) {
  try {
    const Predictions p = predictions_from_json(j, "pred.json");
    EvalData d = testing::make_data(s.frames, p);
    d.predictions_file = "pred.json";
    validate_eval_data(d, "test");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

void expect_error(const SubmissionFixture& s, const Json& j, const std::string& a,
                  const std::string& b) {
  const std::string e = error_of(s, j);
  EXPECT_NE(e.find(a), std::string::npos) << "error: '" << e << "' lacks '" << a << "'";
  EXPECT_NE(e.find(b), std::string::npos) << "error: '" << e << "' lacks '" << b << "'";
}

TEST(Submission, GoodSubmissionRoundTrips) {
  const SubmissionFixture s;
  EXPECT_EQ(error_of(s, s.good_json()), "");
  const auto dir = testing::temp_dir("roundtrip");
  const Predictions p = predictions_from_json(s.good_json(), "x");
  write_predictions(dir / "p.json", p);
  EXPECT_EQ(to_json(read_predictions(dir / "p.json")), to_json(p));
}

TEST(Submission, UnknownFrame) {
  const SubmissionFixture s;
  Json j = s.good_json();
  j["frames"][1]["frame"] = 99;
  expect_error(s, j, "frame 99: /frames/1/frame", "unknown frame");
}

TEST(Submission, FrameListedTwice) {
  const SubmissionFixture s;
  Json j = s.good_json();
  j["frames"][1]["frame"] = 3;
  expect_error(s, j, "frame 3: /frames/1/frame", "listed twice");
}

TEST(Submission, UnknownViews) {
  const SubmissionFixture s;
  Json j = s.good_json();
  j["frames"][0]["reference_view"] = 7;
  expect_error(s, j, "frame 3: /frames/0/reference_view", "unknown view 7");
  j = s.good_json();
  j["frames"][0]["cameras"][1]["view"] = 9;
  expect_error(s, j, "frame 3: /frames/0/cameras/1/view", "unknown view 9");
  j = s.good_json();
  j["frames"][0]["cameras"][1]["view"] = 1;  // the reference itself
  expect_error(s, j, "/frames/0/cameras/1/view", "reference view");
  j = s.good_json();
  j["frames"][0]["cameras"][1]["view"] = 2;
  expect_error(s, j, "/frames/0/cameras/1/view", "listed twice");
  j = s.good_json();
  j["frames"][1]["subjects"][0]["detections"][0] = Json::array({6, 0});
  expect_error(s, j, "frame 4: /frames/1/subjects/0/detections/0/0", "unknown view 6");
}

TEST(Submission, UnknownDetectionIndex) {
  const SubmissionFixture s;
  Json j = s.good_json();
  j["frames"][1]["subjects"][1]["detections"][0] = Json::array({1, 2});  // view 1 has 2
  expect_error(s, j, "frame 4: /frames/1/subjects/1/detections/0/1",
               "unknown detection index 2 in view 1");
  j["frames"][1]["subjects"][1]["detections"][0] = Json::array({1, -1});
  expect_error(s, j, "frame 4", "unknown detection index -1");
}

TEST(Submission, DetectionUsedByTwoSubjects) {
  const SubmissionFixture s;
  Json j = s.good_json();
  j["frames"][0]["subjects"][1]["detections"].push_back(Json::array({2, 0}));  // subject 0's
  expect_error(s, j, "frame 3: /frames/0/subjects/1/detections/2",
               "already used by /frames/0/subjects/0");
}

TEST(Submission, NonFiniteNumbers) {
  const SubmissionFixture s;
  const auto dir = testing::temp_dir("nan");
  // NaN / Infinity literals, as Python's json.dump writes them.
  std::string text = s.good_json().dump(1);
  const std::string key = "\"x\": ";
  const size_t first = text.find(key, text.find("\"frame\": 4"));
  text.replace(first + key.size(), text.find(',', first) - first - key.size(), "NaN");
  std::ofstream(dir / "nan.json") << text;
  try {
    read_predictions(dir / "nan.json");
    ADD_FAILURE() << "NaN accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 4"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("NaN"), std::string::npos) << e.what();
  }
  std::string inf = s.good_json().dump(1);
  const size_t y = inf.find("\"yaw_deg\": ");
  inf.replace(y + 11, inf.find(',', y) - y - 11, "-Infinity");
  std::ofstream(dir / "inf.json") << inf;
  EXPECT_THROW(read_predictions(dir / "inf.json"), InputError);
  // A number too large for a double.
  std::string big = s.good_json().dump(1);
  const size_t x = big.find("\"x\": ");
  big.replace(x + 5, big.find(',', x) - x - 5, "1e999");
  std::ofstream(dir / "big.json") << big;
  try {
    read_predictions(dir / "big.json");
    ADD_FAILURE() << "1e999 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("1e999"), std::string::npos) << e.what();
  }
  // In-memory submissions (not from a file) get the same check.
  Predictions p = predictions_from_json(s.good_json(), "pred.json");
  p.frames[1].subjects[0].y = std::numeric_limits<double>::quiet_NaN();
  EvalData d = testing::make_data(s.frames, p);
  d.predictions_file = "pred.json";
  try {
    validate_eval_data(d, "test");
    ADD_FAILURE() << "NaN accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 4: /frames/1/subjects/0/y"), std::string::npos)
        << e.what();
  }
}

TEST(Submission, YawOutsideRange) {
  const SubmissionFixture s;
  Json j = s.good_json();
  j["frames"][1]["subjects"][0]["yaw_deg"] = 360.5;
  expect_error(s, j, "frame 4", "/frames/1/subjects/0/yaw_deg");
  expect_error(s, j, "outside [-360, 360]", "frame 4");
  j = s.good_json();
  j["frames"][0]["cameras"][0]["yaw_deg"] = -400;
  expect_error(s, j, "/frames/0/cameras/0/yaw_deg", "outside [-360, 360]");
  j["frames"][0]["cameras"][0]["yaw_deg"] = -360;  // the bound itself is fine
  EXPECT_EQ(error_of(s, j), "");
}

TEST(Submission, MissingRequiredFields) {
  const SubmissionFixture s;
  for (const char* key : {"method", "dataset", "frames"}) {
    Json j = s.good_json();
    j.erase(key);
    expect_error(s, j, std::string("/") + key, "required field is missing");
  }
  for (const char* key : {"frame", "reference_view", "cameras", "subjects"}) {
    Json j = s.good_json();
    j["frames"][1].erase(key);
    expect_error(s, j, std::string("/frames/1/") + key, "required field is missing");
  }
  for (const char* key : {"view", "x", "y", "yaw_deg"}) {
    Json j = s.good_json();
    j["frames"][1]["cameras"][0].erase(key);
    expect_error(s, j, "frame 4", std::string("/frames/1/cameras/0/") + key);
  }
  for (const char* key : {"x", "y", "yaw_deg", "detections"}) {
    Json j = s.good_json();
    j["frames"][0]["subjects"][1].erase(key);
    expect_error(s, j, "frame 3", std::string("/frames/0/subjects/1/") + key);
  }
  Json j = s.good_json();
  j["frames"][0]["subjects"][0]["detections"][0] = Json::array({1});
  expect_error(s, j, "/frames/0/subjects/0/detections/0", "expected an array of 2");
  j = s.good_json();
  j["frames"][0]["cameras"][0]["view"] = "2";
  expect_error(s, j, "/frames/0/cameras/0/view", "expected an integer");
}

TEST(Submission, WrongDataset) {
  const SubmissionFixture s;
  Json j = s.good_json();
  j["dataset"] = "other-000000000000";
  expect_error(s, j, "/dataset", "other-000000000000");
}

TEST(Submission, MissingFramesAndCamerasAreAllowed) {
  const SubmissionFixture s;
  Json j = s.good_json();
  j["frames"].erase(1);
  j["frames"][0]["cameras"].erase(0);
  j["frames"][0]["subjects"] = Json::array();
  EXPECT_EQ(error_of(s, j), "");
}

TEST(Detections, JsonLinesAndFolderRoundTripWithSidecar) {
  const SubmissionFixture s;
  DetectionSet set;
  DetectionIdSet ids;
  for (const auto& f : s.frames) {
    set.frames[f.detections.frame] = f.detections;
    ids.frames[f.ids.frame] = f.ids;
  }
  const auto dir = testing::temp_dir("dets");
  write_detections_jsonl(dir / "detections.jsonl", set);
  write_detection_ids_jsonl(dir / "detections_gt.jsonl", ids);
  EXPECT_EQ(default_detection_ids_path(dir / "detections.jsonl"), dir / "detections_gt.jsonl");
  const DetectionSet back = read_detections(dir / "detections.jsonl");
  ASSERT_EQ(back.frames.size(), 2u);
  EXPECT_EQ(to_json(back.frames.at(4)), to_json(set.frames.at(4)));
  const DetectionIdSet ids_back = read_detection_ids(dir / "detections_gt.jsonl");
  EXPECT_EQ(ids_back.frames.at(3).id_of(1, 1), 2);
  EXPECT_EQ(ids_back.frames.at(3).id_of(1, 5), 0);
  EXPECT_NO_THROW(check_detection_ids_cover(back, ids_back, "gt"));

  // Folder layout: one <frame:06d>.json per frame.
  std::filesystem::create_directories(dir / "per_frame");
  for (const auto& [f, fd] : set.frames)
    write_json_atomic(dir / "per_frame" / (frame_stem(f) + ".json"), to_json(fd));
  EXPECT_EQ(read_detections(dir / "per_frame").frames.size(), 2u);
  EXPECT_EQ(default_detection_ids_path(dir / "per_frame"), dir / "per_frame_gt");

  // The sidecar must cover exactly the detections.
  DetectionIdSet short_ids = ids;
  short_ids.frames.at(4).ids_by_view.at(1).pop_back();
  try {
    check_detection_ids_cover(set, short_ids, "gt.jsonl");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 4 view 1"), std::string::npos) << e.what();
  }
}

TEST(Detections, MalformedLinesNameTheLineAndField) {
  const auto dir = testing::temp_dir("dets_bad");
  const SubmissionFixture s;
  Json good = to_json(s.frames[0].detections);
  auto expect_line_error = [&](const Json& bad, const std::string& what) {
    std::ofstream(dir / "d.jsonl") << good.dump() << "\n\n" << bad.dump() << "\n";
    try {
      read_detections(dir / "d.jsonl");
      ADD_FAILURE() << "accepted: " << what;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  Json bad = to_json(s.frames[1].detections);
  bad["views"][0]["detections"][0]["keypoints"].erase(0);
  expect_line_error(bad, "/views/0/detections/0/keypoints");
  bad = to_json(s.frames[1].detections);
  bad["views"][0]["detections"][1]["bbox"][4] = 1.5;
  expect_line_error(bad, "score must be in [0, 1]");
  bad = to_json(s.frames[1].detections);
  bad["views"][1]["view"] = 1;
  expect_line_error(bad, "listed twice");
  expect_line_error(good, "frame 3 listed twice");
  // Sidecar ids are positive or null.
  std::ofstream(dir / "gt.jsonl") << R"({"frame": 1, "views": [{"view": 1, "ids": [3, null, 0]}]})"
                                  << "\n";
  EXPECT_THROW(read_detection_ids(dir / "gt.jsonl"), InputError);
}

TEST(EvalData, SidecarIdsMustBeSubjectsOfTheFrame) {
  const SubmissionFixture s;
  EvalData d = testing::make_data(s.frames, predictions_from_json(s.good_json(), "p"));
  d.ids.frames.at(4).ids_by_view.at(2)[0] = 42;
  try {
    validate_eval_data(d, "test");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("subject id 42"), std::string::npos) << e.what();
  }
}

TEST(EvalData, LoadsFromFilesAndRefusesBeforeWriting) {
  const SubmissionFixture s;
  const auto dir = testing::temp_dir("load");
  EvalData d = testing::make_data(s.frames, predictions_from_json(s.good_json(), "p"));
  const EvalPaths paths = testing::write_fixture(dir, d);
  const EvalData back = load_eval_data(paths, "test");
  EXPECT_EQ(back.annotations.size(), 2u);
  const EvalResult r = evaluate(back, EvalOptions{});
  EXPECT_DOUBLE_EQ(r.cameras.pos_at_percent[0], 100.0);
  EXPECT_DOUBLE_EQ(r.association.frame_mean.f1, 100.0);
  EXPECT_THROW(load_eval_data(paths, "train"), InputError);  // no such split
}

TEST(EvaluateSubmission, WritesTheReportAndNothingForABadSubmission) {
  const SubmissionFixture s;
  const auto dir = testing::temp_dir("evaluate_submission");
  EvalData d = testing::make_data(s.frames, predictions_from_json(s.good_json(), "p"));
  EvalRequest r;
  r.paths = testing::write_fixture(dir, d);
  r.report.command = "csrd eval (test)";
  r.out = dir / "report";
  r.curves = true;
  const SubmissionReport rep = evaluate_submission(r);
  EXPECT_DOUBLE_EQ(rep.result.association.frame_mean.f1, 100.0);
  ASSERT_GE(rep.files.size(), 3u);  // metrics.json, metrics.csv, curves
  for (const auto& f : rep.files) EXPECT_TRUE(std::filesystem::exists(f)) << f;
  // metrics.json holds what the call returns.
  EXPECT_EQ(read_json_file(r.out / "metrics.json"), rep.metrics);
  EXPECT_EQ(rep.metrics.value("command", ""), "csrd eval (test)");

  // A submission naming a frame the dataset lacks: refused, no report folder.
  Json bad = s.good_json();
  bad["frames"][1]["frame"] = 99;
  write_json_atomic(dir / "bad.json", bad);
  EvalRequest rb = r;
  rb.paths.predictions = dir / "bad.json";
  rb.out = dir / "bad_report";
  EXPECT_THROW(evaluate_submission(rb), InputError);
  EXPECT_FALSE(std::filesystem::exists(rb.out));

  // Swapping in another submission scores it against the data already loaded.
  EvalData loaded = load_eval_data(r.paths, "test");
  EXPECT_THROW(swap_predictions(loaded, dir / "bad.json", "test"), InputError);
  Json half = s.good_json();
  half["frames"].erase(1);
  write_json_atomic(dir / "half.json", half);
  swap_predictions(loaded, dir / "half.json", "test");
  EXPECT_EQ(loaded.predictions.frames.size(), 1u);
  EvalRequest rh = r;
  rh.out = dir / "half_report";
  rh.curves = false;
  const SubmissionReport half_rep = evaluate_submission(loaded, rh);
  EXPECT_EQ(half_rep.result.frames_predicted, 1);
  EXPECT_EQ(half_rep.files.size(), 2u);
}

}  // namespace
}  // namespace csrd
