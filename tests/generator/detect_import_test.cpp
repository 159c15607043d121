// csrd detect --from: Hungarian assignment (against brute force) and IoU id matching of
// a hand-made OpenPifPaf-style file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <numeric>

#include "core/assignment.h"
#include "core/dataset_files.h"
#include "core/error.h"
#include "core/json_io.h"
#include "core/rng.h"
#include "generator/detections_import.h"
#include "tests/generator/small_dataset.h"

namespace csrd {
namespace {

namespace fs = std::filesystem;

using csrd::testing::small_dataset;
fs::path fresh_dir(const std::string& name) {
  return csrd::testing::fresh_dir("detect_import", name);
}

double brute_force_min(const std::vector<std::vector<double>>& c) {
  const int n = c.size(), m = c[0].size();
  // Rows <= columns: every row takes a distinct column; else transpose.
  std::vector<std::vector<double>> a = c;
  if (n > m) {
    a.assign(m, std::vector<double>(n));
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < m; ++j) a[j][i] = c[i][j];
  }
  const int rows = a.size(), cols = a[0].size();
  std::vector<int> perm(cols);
  std::iota(perm.begin(), perm.end(), 0);
  double best = 1e300;
  do {
    double s = 0;
    for (int i = 0; i < rows; ++i) s += a[i][perm[i]];
    best = std::min(best, s);
  } while (std::next_permutation(perm.begin(), perm.end()));
  return best;
}

TEST(DetectImport, HungarianMatchesBruteForceWithTies) {
  Rng rng(42);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = rng.uniform_int(1, 6), m = rng.uniform_int(1, 6);
    std::vector<std::vector<double>> c(n, std::vector<double>(m));
    for (auto& row : c)
      for (auto& v : row)
        v = trial % 3 == 0 ? rng.uniform_int(0, 3) : rng.uniform(-1.0, 5.0);  // ties too
    std::vector<double> flat;
    for (const auto& row : c) flat.insert(flat.end(), row.begin(), row.end());
    const std::vector<int> a = min_cost_assignment(flat, n, m);
    ASSERT_EQ(a.size(), static_cast<size_t>(n));
    std::vector<int> used(m, 0);
    double s = 0;
    int assigned = 0;
    for (int i = 0; i < n; ++i) {
      if (a[i] < 0) continue;
      ASSERT_LT(a[i], m);
      EXPECT_EQ(used[a[i]]++, 0);
      s += c[i][a[i]];
      ++assigned;
    }
    EXPECT_EQ(assigned, std::min(n, m));
    EXPECT_NEAR(s, brute_force_min(c), 1e-9) << n << "x" << m;
  }
}

TEST(DetectImport, HandMadeFileGetsIdsByIou) {
  const fs::path root = small_dataset();
  const DatasetManifest manifest = read_dataset_manifest(root);
  const auto frames = read_dataset_frames(root, manifest, Split::all());
  // Pick the view with the most annotations in frame 0.
  const FrameAnnotation& f = frames.front();
  const ViewAnnotation* va = &f.views.front();
  for (const auto& v : f.views)
    if (v.annotations.size() > va->annotations.size()) va = &v;
  const PinholeCamera& cam = f.find_camera(va->view)->camera;
  std::vector<std::pair<Box, int>> gt;
  for (const auto& a : va->annotations) {
    Box b;
    if (detector_visible_box(a, cam, b) && b[2] - b[0] > 4 && b[3] - b[1] > 4)
      gt.push_back({b, a.id});
  }
  ASSERT_GE(gt.size(), 2u);
  // Predictions in reverse order, each box shrunk a little (IoU ~ 0.8), plus one box far from
  // everybody (a false positive) and one that covers a quarter of the first box (IoU 0.25).
  Json preds = Json::array();
  std::vector<int> expected;  // by descending score = file order here
  const auto pred = [&](const Box& b, double score) {
    Json kps = Json::array();
    for (int j = 0; j < kNumCocoJoints; ++j)
      kps.push_back((b[0] + b[2]) / 2), kps.push_back((b[1] + b[3]) / 2), kps.push_back(0.7);
    return Json{
        {"keypoints", kps}, {"bbox", {b[0], b[1], b[2] - b[0], b[3] - b[1]}}, {"score", score}};
  };
  double score = 0.9;
  for (auto it = gt.rbegin(); it != gt.rend(); ++it) {
    const Box& b = it->first;
    const double w = b[2] - b[0], h = b[3] - b[1];
    preds.push_back(
        pred({b[0] + 0.05 * w, b[1] + 0.05 * h, b[2] - 0.05 * w, b[3] - 0.05 * h}, score));
    expected.push_back(it->second);
    score -= 0.01;
  }
  preds.push_back(pred({-500, -500, -400, -300}, 0.3));  // nowhere near anybody
  expected.push_back(0);
  const Box& b0 = gt.front().first;
  preds.push_back(pred({b0[0], b0[1], (b0[0] + b0[2]) / 2, (b0[1] + b0[3]) / 2}, 0.2));
  expected.push_back(0);  // IoU 0.25 < 0.5, and the subject is taken anyway

  const fs::path dir = fresh_dir("file");
  fs::create_directories(dir / "pifpaf");
  // One image inline, the same predictions for another frame through an OpenPifPaf file.
  write_json_atomic(dir / "pifpaf" / "second.json", preds);
  const Json file = {
      {"images", Json::array({{{"frame", f.frame}, {"view", va->view}, {"predictions", preds}}})}};
  write_json_atomic(dir / "in.json", file);
  ImportResult r = import_detections(dir / "in.json", frames);
  ASSERT_EQ(r.detections.frames.size(), 1u);
  const FrameDetections& fd = r.detections.frames.at(f.frame);
  EXPECT_EQ(fd.views.size(), f.views.size());  // every view of the frame, empty ones too
  EXPECT_EQ(fd.find_view(va->view)->detections.size(), expected.size());
  EXPECT_EQ(r.ids.frames.at(f.frame).ids_by_view.at(va->view), expected);
  EXPECT_EQ(r.stats.false_positives, 2);

  Json file2 = {
      {"images",
       Json::array({{{"frame", f.frame}, {"view", va->view}, {"file", "pifpaf/second.json"}}})}};
  write_json_atomic(dir / "in2.json", file2);
  const ImportResult r2 = import_detections(dir / "in2.json", frames);
  EXPECT_EQ(dump_json(to_json(r2.detections.frames.at(f.frame))), dump_json(to_json(fd)));

  // Errors name the file and the field.
  Json bad = {
      {"images", Json::array({{{"frame", 99999}, {"view", 1}, {"predictions", Json::array()}}})}};
  write_json_atomic(dir / "bad.json", bad);
  try {
    import_detections(dir / "bad.json", frames);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << e.what();
  }
  Json dup = {{"images", Json::array({file["images"][0], file["images"][0]})}};
  write_json_atomic(dir / "dup.json", dup);
  EXPECT_THROW(import_detections(dir / "dup.json", frames), InputError);
}

}  // namespace
}  // namespace csrd
