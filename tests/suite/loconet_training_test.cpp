// `csrd train` as a library call (pipeline/loconet_training.h) on a small generated
// dataset with simulated detections: the same request gives the same weights, held-out
// frames are kept out of training, --init with --evaluate-only trains nothing, and bad
// requests are InputErrors naming their flag.
#include "pipeline/loconet_training.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/json_io.h"
#include "tests/suite/train_fixture.h"

namespace csrd {
namespace {

namespace fs = std::filesystem;

const csrd::testing::TrainFixture& fixture() { return csrd::testing::train_fixture(); }

LocoNetTrainRequest small_request() {
  LocoNetTrainRequest r;
  r.sources = {{fixture().dataset, fixture().detections}};
  r.val_every = 4;  // frames 0 and 4 held out
  r.train.net.hidden = 16;
  r.train.epochs = 2;
  r.train.batch = 64;
  return r;
}

TEST(LocoNetTraining, SameRequestSameWeightsAndProvenance) {
  size_t train = 0, held = 0;
  std::vector<std::string> stages;
  LocoNetTrainProgress p;
  p.samples = [&](size_t t, size_t v, size_t, size_t) { train = t, held = v; };
  p.evaluated = [&](const std::string& stage, const LocoNetHeldout& h) {
    stages.push_back(stage);
    EXPECT_EQ(static_cast<size_t>(h.samples.count), held);
  };
  const LocoNetTrainResult a = train_loconet_on_datasets(small_request(), p);
  ASSERT_TRUE(a.trained);
  EXPECT_GT(train, held);
  EXPECT_GT(held, 0u);
  EXPECT_EQ(stages, std::vector<std::string>{"pre-trained"});
  EXPECT_EQ(a.preset, "csrd2");
  const Json& info = a.net.info_const();
  EXPECT_EQ(info.at("samples").get<size_t>(), train);
  EXPECT_EQ(info.at("split").get<std::string>(), "train");
  EXPECT_EQ(info.at("heldout").at("count").get<size_t>(), held);

  const fs::path dir = csrd::testing::fresh_dir("loconet_training", "out");
  fs::create_directories(dir);
  // The header line holds the training time; the weights after it must be the same bytes.
  const auto weights = [&](const LocoNet& net, const std::string& name) {
    net.save(dir / name);
    const std::string bytes = read_file_bytes(dir / name);
    return bytes.substr(bytes.find('\n', bytes.find('\n') + 1) + 1);
  };
  const std::string wa = weights(a.net, "a.bin");
  EXPECT_GT(wa.size(), 4u * 16 * 16);  // float32 weights, at least the hidden layers'
  EXPECT_EQ(weights(train_loconet_on_datasets(small_request()).net, "b.bin"), wa);
  // Another seed trains other weights: the comparison above can fail.
  LocoNetTrainRequest other = small_request();
  other.train.seed = 2;
  EXPECT_NE(weights(train_loconet_on_datasets(other).net, "c.bin"), wa);

  // --init + --evaluate-only: evaluates, trains nothing.
  LocoNetTrainRequest eval = small_request();
  eval.init = dir / "a.bin";
  eval.evaluate_only = true;
  stages.clear();
  EXPECT_FALSE(train_loconet_on_datasets(eval, p).trained);
  EXPECT_EQ(stages, std::vector<std::string>{"initial"});
}

TEST(LocoNetTraining, BadRequestsNameTheirFlag) {
  const auto flag_of = [](const LocoNetTrainRequest& r) -> std::string {
    try {
      train_loconet_on_datasets(r);
    } catch (const InputError& e) {
      return e.field();
    }
    return "";
  };
  LocoNetTrainRequest r = small_request();
  r.evaluate_only = true;
  EXPECT_EQ(flag_of(r), "--evaluate-only");
  r = small_request();
  r.sources.clear();
  EXPECT_EQ(flag_of(r), "--dataset");
  r = small_request();
  r.split = "test";  // the fixture has no test frames
  EXPECT_EQ(flag_of(r), "--dataset");
}

}  // namespace
}  // namespace csrd
