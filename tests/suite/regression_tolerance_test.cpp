// Bootstrap tolerances against the two things they must tell apart, on the committed
// csrd5-small benchmark (its preset, overrides and 24 test frames; five views, so
// clusters of three or more members exist). The paper's centroid selection broken on
// purpose (each cluster of more than two members fused to the member farthest from the
// centroid instead of nearest: the README's demonstration) must still fail the check,
// and a method whose frames flip between runs (bevsee-random drawing other candidates
// on a quarter of the frames) must not. The break is applied to the methods'
// predictions, from the pipeline's own per-view points and predicted camera poses; the
// test first checks that the same reconstruction with "nearest" gives back the shipped
// fusion, so the break is exactly that of the fusion code.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "core/detections.h"
#include "core/rng.h"
#include "eval/metrics_report.h"
#include "pipeline/loconet.h"
#include "pipeline/methods.h"
#include "pipeline/pipeline.h"
#include "pipeline/sam.h"
#include "suite/regression.h"
#include "suite_scratch.h"

namespace csrd {
namespace {
namespace fs = std::filesystem;

const fs::path& scratch() { return testing::suite_scratch(); }

fs::path committed_baseline(const std::string& name) {
  // CSRD_TEST_DATA_DIR is <source>/tests/data.
  return fs::path(CSRD_TEST_DATA_DIR).parent_path().parent_path() / "baselines" / name;
}

// The bench of csrd5-small with a few methods, a baseline recorded from it the way
// `csrd regress --update` does, and what the tests need to make other predictions.
struct Fixture {
  BenchResult bench;
  RegressionBaseline baseline;
  DatasetManifest manifest;
  TunedParams tuned;
  std::unique_ptr<LocoNet> loconet;
  DetectionSet detections;
  std::map<int, std::vector<ViewFeatures>> features;  // per frame, LocoNet points only
};

const Fixture& fixture() {
  static const Fixture* f = [] {
    auto* x = new Fixture;
    RegressionBaseline b = read_baseline(committed_baseline("csrd5-small.json"));
    b.methods = {"bevsee", "bevsee-random", "oracle-ids"};
    // The mild pifpaf detections: bevsee then associates enough people that breaking its
    // fusion shows beyond its spread (under the calibrated detector it finds too few).
    b.detector = "pifpaf";
    BenchRequest r = bench_request_of(b);
    r.out = scratch() / "bench";
    r.cache = scratch() / "cache";
    r.figure_frames = 0;
    r.quiet = true;
    x->bench = run_bench(r);
    // A fresh baseline of this run: metrics, bootstrap tolerances, fingerprints.
    b.metrics.clear();
    b.tolerances.clear();
    b.method_tolerances.clear();
    b.tolerance_rule.reset();
    b.fingerprints.reset();
    b.history = Json::array();
    BaselineMeasurement m;
    m.dataset_id = x->bench.dataset_id;
    m.metrics = measured_metrics(x->bench);
    m.spreads = metric_spreads(x->bench, ToleranceRule{});
    m.fingerprints = bench_fingerprints(x->bench);
    update_baseline(b, m, "test baseline", "2026-01-01");
    x->baseline = b;

    x->manifest = read_dataset_manifest(x->bench.dataset_dir);
    const std::string mp = model_preset(x->manifest.preset);
    x->tuned = read_tuned_params(default_tuned_params_path(mp));
    x->loconet = std::make_unique<LocoNet>(LocoNet::load(default_loconet_path(mp)));
    x->detections = read_detections(x->bench.detections);
    for (const FrameInputs& in :
         frame_inputs(x->bench.dataset_dir, x->manifest, x->detections, "test", false))
      x->features[in.frame] = extract_features(in, *x->loconet);
    return x;
  }();
  return *f;
}

const MethodOutcome& outcome(const std::string& method) {
  for (const MethodOutcome& m : fixture().bench.methods)
    if (m.name == method) return m;
  throw std::runtime_error("no method " + method);
}

// The metrics of `predictions` on the fixture's dataset and detections.
std::map<std::string, double> metrics_of(const Predictions& predictions, const fs::path& file) {
  const Fixture& f = fixture();
  write_predictions(file, predictions);
  const EvalData data = load_eval_data(
      {f.bench.dataset_dir, f.bench.detections, f.bench.detection_ids, file}, "test");
  std::map<std::string, double> out;
  for (const auto& [k, v] : flat_metrics(evaluate(data, EvalOptions{}))) out[k] = v;
  return out;
}

struct FusionCheck {
  int clusters = 0;    // subjects with more than two members
  int reproduced = 0;  // whose point is the member nearest the centroid
};

// Each subject of more than two members moved to its member farthest from the members'
// centroid (the member points: each detection's LocoNet point through its view's
// predicted pose, as the registration fuses them).
Predictions farthest_member_fusion(const Predictions& p, FusionCheck& check) {
  Predictions out = p;
  for (FramePrediction& fp : out.frames) {
    const std::vector<ViewFeatures>& views = fixture().features.at(fp.frame);
    std::map<int, RelativePose> pose{{fp.reference_view, RelativePose{}}};
    for (const PredictedCamera& c : fp.cameras) pose[c.view] = {c.x, c.y, c.yaw_deg};
    for (PredictedSubject& s : fp.subjects) {
      if (s.detections.size() <= 2) continue;
      std::vector<BevPoint> members;
      for (const DetectionRef& d : s.detections)
        for (const ViewFeatures& v : views)
          if (v.view == d.view && pose.count(d.view))
            members.push_back(transform_point(pose.at(d.view), v.points.at(d.index)));
      if (members.size() != s.detections.size()) continue;
      double cx = 0, cy = 0;
      for (const BevPoint& q : members) cx += q.x / members.size(), cy += q.y / members.size();
      size_t nearest = 0, farthest = 0;
      for (size_t i = 0; i < members.size(); ++i) {
        const double d = std::hypot(members[i].x - cx, members[i].y - cy);
        if (d < std::hypot(members[nearest].x - cx, members[nearest].y - cy)) nearest = i;
        if (d > std::hypot(members[farthest].x - cx, members[farthest].y - cy)) farthest = i;
      }
      ++check.clusters;
      check.reproduced += std::hypot(members[nearest].x - s.x, members[nearest].y - s.y) < 0.01;
      s.x = members[farthest].x;
      s.y = members[farthest].y;
      s.yaw_deg = members[farthest].yaw_deg;
    }
  }
  return out;
}

int worse_rows(const RegressionReport& r, const std::string& method) {
  int n = 0;
  for (const MetricChange& c : r.changes)
    n += c.method == method && c.status == ChangeStatus::kWorse;
  return n;
}

ChangeStatus status_of(const RegressionReport& r, const std::string& method,
                       const std::string& metric) {
  for (const MetricChange& c : r.changes)
    if (c.method == method && c.metric == metric) return c.status;
  ADD_FAILURE() << "no row " << method << " " << metric;
  return ChangeStatus::kSame;
}

// One test (one process under CTest): the benchmark's dataset is generated once.
void baseline_is_per_method_and_passes_itself() {
  const Fixture& f = fixture();
  ASSERT_TRUE(f.baseline.tolerance_rule.has_value());
  ASSERT_TRUE(f.baseline.fingerprints.has_value());
  EXPECT_TRUE(f.baseline.tolerances.empty());
  for (const std::string method : {"bevsee", "bevsee-random", "oracle-ids"}) {
    const auto& tol = f.baseline.method_tolerances.at(method);
    EXPECT_EQ(tol.size(), f.baseline.metrics.at(method).size()) << method;
    for (const auto& [metric, t] : tol)
      EXPECT_GE(t, tolerance_floor(*f.baseline.tolerance_rule, metric)) << method << " " << metric;
  }
  // The spread differs by method: the oracle's associations are perfect (F1 at the floor).
  EXPECT_DOUBLE_EQ(f.baseline.method_tolerances.at("oracle-ids").at("F1"),
                   f.baseline.tolerance_rule->floor_points);
  EXPECT_GT(f.baseline.method_tolerances.at("bevsee").at("F1"),
            f.baseline.tolerance_rule->floor_points);
  const BenchFingerprints now = bench_fingerprints(f.bench);
  const RegressionReport r =
      compare_to_baseline(f.baseline, measured_metrics(f.bench), f.bench.dataset_id, &now);
  EXPECT_FALSE(r.failed());
  EXPECT_FALSE(r.moved());
  ASSERT_TRUE(r.inputs.has_value());
  EXPECT_EQ(r.inputs->stage, DifferingStage::kNone);
}

void centroid_selection_break_is_still_worse() {
  const Fixture& f = fixture();
  MethodMetrics measured = f.baseline.metrics;
  BenchResult broken_run = f.bench;
  for (const std::string method : {"bevsee", "oracle-ids"}) {
    FusionCheck check;
    const Predictions broken =
        farthest_member_fusion(read_predictions(outcome(method).predictions), check);
    // Enough clusters to matter, and the reconstruction is the shipped fusion.
    EXPECT_GT(check.clusters, 50) << method;
    EXPECT_GE(check.reproduced, 0.95 * check.clusters) << method;
    const fs::path file = scratch() / ("broken_" + method + ".json");
    measured[method] = metrics_of(broken, file);
    for (MethodOutcome& m : broken_run.methods)
      if (m.name == method) m.predictions = file;
  }
  BenchFingerprints now = bench_fingerprints(broken_run);
  now.build = "a-rebuilt-csrd";  // the break is a code change
  const RegressionReport r = compare_to_baseline(f.baseline, measured, f.bench.dataset_id, &now);
  const std::string table = regression_table(r);
  EXPECT_TRUE(r.failed()) << table;
  EXPECT_GE(worse_rows(r, "bevsee"), 1) << table;
  EXPECT_GE(worse_rows(r, "oracle-ids"), 3) << table;
  // The oracle's associations do not depend on the images: the subject metrics of the
  // README's example move by several standard deviations.
  EXPECT_EQ(status_of(r, "oracle-ids", "Sub.Pos@1"), ChangeStatus::kWorse) << table;
  EXPECT_EQ(status_of(r, "oracle-ids", "Match.Sub.Pos.Avg"), ChangeStatus::kWorse) << table;
  EXPECT_EQ(worse_rows(r, "bevsee-random"), 0) << table;  // untouched
  // And the report says first that the data are the same and which methods changed.
  ASSERT_TRUE(r.inputs.has_value());
  EXPECT_EQ(r.inputs->stage, DifferingStage::kPredictions);
  EXPECT_EQ(table.find("dataset and detections identical; predictions of bevsee, oracle-ids "
                       "differ: the code of these methods changed"),
            0u)
      << table;
}

void frames_flipping_between_runs_are_tolerated() {
  const Fixture& f = fixture();
  const std::string method = "bevsee-random";
  const Predictions recorded = read_predictions(outcome(method).predictions);
  const std::vector<FrameInputs> frames =
      frame_inputs(f.bench.dataset_dir, f.manifest, f.detections, "test", true);
  for (uint64_t seed = 2; seed <= 6; ++seed) {
    // Another run that draws other candidates: a quarter of the frames come out as in it.
    MethodSpec spec = method_spec(method, f.tuned);
    spec.params.pose.seed = seed;
    const Predictions other =
        run_method(spec, frames, *f.loconet, f.manifest.dataset_id, f.tuned, nullptr);
    Predictions flipped = recorded;
    int n = 0;
    for (FramePrediction& fp : flipped.frames) {
      const FramePrediction* o = other.find_frame(fp.frame);
      if (o && hash_keys({seed, static_cast<uint64_t>(fp.frame)}) % 4 == 0) {
        fp = *o;
        ++n;
      }
    }
    ASSERT_GT(n, 0);
    MethodMetrics measured = f.baseline.metrics;
    measured[method] = metrics_of(flipped, scratch() / "flipped.json");
    const RegressionReport r = compare_to_baseline(f.baseline, measured, f.bench.dataset_id);
    EXPECT_TRUE(r.moved()) << "seed " << seed;
    EXPECT_FALSE(r.failed()) << "seed " << seed << ", " << n << " frames flipped\n"
                             << regression_table(r);
  }
}

TEST(RegressionTolerance, CentroidBreakIsWorseAndFlippingFramesAreNot) {
  {
    SCOPED_TRACE("the baseline recorded from the bench");
    baseline_is_per_method_and_passes_itself();
  }
  {
    SCOPED_TRACE("centroid-selection break");
    centroid_selection_break_is_still_worse();
  }
  {
    SCOPED_TRACE("frames flipping between runs");
    frames_flipping_between_runs_are_tolerated();
  }
}

}  // namespace
}  // namespace csrd
