// `csrd tune` as a library call (pipeline/tune_dataset.h) on a small generated train split
// with simulated detections: the same request gives the same parameters file, the gates
// it chooses are grid points with the F1 they scored, a run from a parameters file keeps
// what it holds, and bad requests are InputErrors naming what is wrong.
#include "pipeline/tune_dataset.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "core/error.h"
#include "core/json_io.h"
#include "tests/suite/train_fixture.h"

namespace csrd {
namespace {

namespace fs = std::filesystem;

const csrd::testing::TrainFixture& fixture() { return csrd::testing::train_fixture(); }

TuneRequest gates_only() {
  TuneRequest r;
  r.dataset = fixture().dataset.string();
  r.detections = fixture().detections.string();
  r.selfsup = r.reid = r.cnn = false;
  return r;
}

std::string written(const TuneResult& r, const std::string& name) {
  const fs::path path = fixture().dir / name;
  write_tuned_params(path, r.tuned, r.provenance);
  return read_file_bytes(path);
}

TEST(TuneDataset, SameRequestSameParametersAndGridPoints) {
  std::ostringstream log;
  TuneRequest req = gates_only();
  req.log = &log;
  const TuneResult a = tune_dataset(req);
  EXPECT_EQ(a.preset, "csrd2");
  EXPECT_NE(log.str().find("8 train frames"), std::string::npos) << log.str();
  // The gates are points of the searched grid.
  const double k = a.tuned.min_similarity / 0.05;
  EXPECT_NEAR(k, std::round(k), 1e-9);
  EXPECT_TRUE(a.tuned.max_angle_deg == 30 || a.tuned.max_angle_deg == 60 ||
              a.tuned.max_angle_deg == 90 || a.tuned.max_angle_deg == 180);
  const double f1 = a.provenance.at("histogram_train_f1").get<double>();
  EXPECT_GT(f1, 0.0);
  EXPECT_LE(f1, 1.0);
  EXPECT_EQ(a.provenance.at("dataset").get<std::string>(),
            read_dataset_manifest(fixture().dataset).dataset_id);
  EXPECT_EQ(written(a, "a.json"), written(tune_dataset(gates_only()), "b.json"));

  // From a parameters file: the gate search is skipped and its values kept.
  TuneRequest from = gates_only();
  from.from = (fixture().dir / "a.json").string();
  const TuneResult c = tune_dataset(from);
  EXPECT_EQ(c.tuned.min_similarity, a.tuned.min_similarity);
  EXPECT_EQ(c.provenance.at("from").get<std::string>(), "a.json");
  // The file's provenance is kept, with where it came from.
  EXPECT_EQ(c.provenance.at("histogram_train_f1"), a.provenance.at("histogram_train_f1"));
}

TEST(TuneDataset, BadRequestsAreNamed) {
  const auto error_of = [](const TuneRequest& r) -> std::string {
    try {
      tune_dataset(r);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  TuneRequest r = gates_only();
  r.multiview_dataset = fixture().dataset.string();  // and no --reid
  EXPECT_NE(error_of(r).find("needs --reid"), std::string::npos) << error_of(r);
  r.reid = true;  // a two-view dataset cannot choose the multi-view gate
  EXPECT_NE(error_of(r).find("more than two views"), std::string::npos) << error_of(r);
  r = gates_only();
  r.detections = (fixture().dir / "missing.jsonl").string();
  EXPECT_NE(error_of(r).find("missing.jsonl"), std::string::npos) << error_of(r);
}

}  // namespace
}  // namespace csrd
