// The re-id network as csrd runs it: OpenCV DNN against the torch outputs the training
// script recorded for the shipped ONNX file (tests/data/reid/), independence from batch and
// thread, the crop geometry, the self-supervised weights, and the errors for a missing or
// corrupt file.
#include <gtest/gtest.h>

#include <fstream>

#include <tbb/parallel_for.h>

#include "core/error.h"
#include "core/json_io.h"
#include "core/rng.h"
#include "core/sha256.h"
#include "pipeline/pipeline.h"
#include "pipeline/reid_crops.h"
#include "pipeline/reid_network.h"
#include "pipeline/self_supervision.h"

namespace csrd {
namespace {

const std::filesystem::path kFixture = std::filesystem::path(CSRD_TEST_DATA_DIR) / "reid";

const ReidNetwork& shipped() {
  static const ReidNetwork net = ReidNetwork::load(default_reid_network_path("csrd2"));
  return net;
}

std::vector<BgrImage> fixture_crops(const Json& fixture) {
  std::vector<BgrImage> crops;
  for (const auto& name : fixture["crops"])
    crops.push_back(read_bgr_image(kFixture / name.get<std::string>()));
  return crops;
}

std::string expect_input_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

TEST(ReidNetwork, OpenCvMatchesTorchOnTheFixture) {
  const Json fixture = read_json_file(kFixture / "torch_embeddings.json");
  // The fixture was written with the shipped network: a retrained network needs a new one.
  ASSERT_EQ(fixture["onnx_sha256"].get<std::string>(),
            shipped().card()["onnx_sha256"].get<std::string>());
  const std::vector<BgrImage> crops = fixture_crops(fixture);
  ASSERT_GE(crops.size(), 2u);
  const std::vector<VecX> got = shipped().embed_crops(crops);
  ASSERT_EQ(got.size(), crops.size());
  for (size_t i = 0; i < crops.size(); ++i) {
    const auto& row = fixture["embeddings"][i];
    ASSERT_EQ(static_cast<int>(row.size()), shipped().dims());
    VecX want(shipped().dims());
    for (int k = 0; k < want.size(); ++k) want(k) = row[k].get<double>();
    want.normalize();  // csrd L2-normalises; torch's recorded output is the raw embedding
    EXPECT_LT((got[i] - want).cwiseAbs().maxCoeff(), 1e-5) << fixture["crops"][i];
    EXPECT_NEAR(got[i].norm(), 1.0, 1e-12);
  }
}

TEST(ReidNetwork, EmbeddingsDoNotDependOnBatchOrThread) {
  const Json fixture = read_json_file(kFixture / "torch_embeddings.json");
  const std::vector<BgrImage> crops = fixture_crops(fixture);
  const std::vector<VecX> batch = shipped().embed_crops(crops);
  std::vector<BgrImage> reversed(crops.rbegin(), crops.rend());
  const std::vector<VecX> back = shipped().embed_crops(reversed);
  std::vector<std::vector<VecX>> alone(crops.size());
  tbb::parallel_for(size_t{0}, crops.size(),
                    [&](size_t i) { alone[i] = shipped().embed_crops({crops[i]}); });
  for (size_t i = 0; i < crops.size(); ++i) {
    EXPECT_EQ(batch[i], back[crops.size() - 1 - i]) << i;
    EXPECT_EQ(batch[i], alone[i].front()) << i;
  }
}

TEST(ReidNetwork, SamePersonIsMoreSimilarThanAnother) {
  // The fixture's crops are of held-out people; the similarity is a calibrated
  // probability in (0, 1) and a crop is its own best match.
  const Json fixture = read_json_file(kFixture / "torch_embeddings.json");
  const std::vector<VecX> e = shipped().embed_crops(fixture_crops(fixture));
  for (size_t i = 0; i < e.size(); ++i)
    for (size_t j = 0; j < e.size(); ++j) {
      const double s = shipped().similarity(e[i], e[j]);
      EXPECT_GT(s, 0.0);
      EXPECT_LT(s, 1.0);
      if (i != j) {
        EXPECT_LT(s, shipped().similarity(e[i], e[i]));
      }
    }
  EXPECT_GT(shipped().similarity(e[0], e[0]), 0.9);
}

TEST(ReidNetwork, WeightedCosineWithEqualWeightsIsTheCosine) {
  Rng rng = Rng::stream({5, 1});
  VecX a(16), b(16);
  for (int k = 0; k < 16; ++k) a(k) = rng.normal(0, 1), b(k) = rng.normal(0, 1);
  const double cosine = a.dot(b) / (a.norm() * b.norm());
  EXPECT_NEAR(weighted_cosine(a, b, VecX()), cosine, 1e-15);
  EXPECT_NEAR(weighted_cosine(a, b, VecX::Constant(16, 3.0)), cosine, 1e-15);
  // All weight on one dimension: the sign of that product.
  VecX w = VecX::Zero(16);
  w(3) = 1;
  EXPECT_NEAR(weighted_cosine(a, b, w), a(3) * b(3) > 0 ? 1.0 : -1.0, 1e-12);
  EXPECT_EQ(weighted_cosine(VecX::Zero(16), b, VecX()), 0.0);
}

TEST(ReidCrop, BoxWidenedToHalfItsHeightAndGreyOutsideTheImage) {
  // A 200 x 100 image: black, with a white 40 x 80 box at (60, 10).
  BgrImage image{200, 100, std::vector<unsigned char>(200 * 100 * 3, 0)};
  for (int y = 10; y < 90; ++y)
    for (int x = 60; x < 100; ++x)
      for (int c = 0; c < 3; ++c) image.bgr[(y * 200 + x) * 3 + c] = 255;
  Detection d;
  d.bbox = {60, 10, 100, 90, 1.0};  // exactly 1:2: the crop is the box
  const BgrImage crop = reid_crop(image, d);
  ASSERT_EQ(crop.width, kReidCropWidth);
  ASSERT_EQ(crop.height, kReidCropHeight);
  auto at = [&](int x, int y) { return crop.bgr[(y * crop.width + x) * 3]; };
  EXPECT_EQ(at(0, 0), 255);
  EXPECT_EQ(at(kReidCropWidth - 1, kReidCropHeight - 1), 255);
  // A box 20 px wide, 80 high at the image's right edge: widened to 40 px, half outside.
  d.bbox = {185, 10, 205, 90, 1.0};
  const BgrImage edge = reid_crop(image, d);
  EXPECT_EQ(edge.bgr[(64 * kReidCropWidth + kReidCropWidth - 2) * 3], 128);  // beyond the edge
  EXPECT_EQ(edge.bgr[(64 * kReidCropWidth + 2) * 3], 0);                     // inside, black
}

TEST(ReidNetwork, SelfSupervisedWeightsLowerTheLoss) {
  // One frame, two views of four people on a line, facing four ways; the registration
  // places them exactly, so the pseudo-similarity says who is who. Embeddings: dimension 0
  // carries identity weakly, the others a per-view nuisance that hides it, so the network's
  // rows are flatter than the pseudo-similarity's and the identity dimension must gain.
  SelfSupervisionFrame f;
  Rng rng = Rng::stream({9, 2});
  const int dims = 32;
  const ReidCalibration calibration{-4.0, 8.0};
  for (int v = 0; v < 2; ++v) {
    ViewFeatures view;
    view.view = v + 1;
    for (int i = 0; i < 4; ++i) {
      view.points.push_back({2.0 * i, 5.0, 90.0 * i});
      VecX e(dims);
      for (int k = 0; k < dims; ++k) e(k) = rng.normal(0, 1);
      e(0) = 1.0 * (i - 1.5);
      view.reid.push_back(e.normalized());
    }
    f.views.push_back(view);
  }
  f.registration.cameras[1] = RelativePose{};
  f.registration.cameras[2] = RelativePose{};
  SelfSupervisionOptions none, some;
  none.epochs = 1;
  some.epochs = 100;
  double loss_before = 0, loss_after = 0;
  train_cnn_selfsup_weights({f}, dims, calibration, none, &loss_before);
  const VecX w = train_cnn_selfsup_weights({f}, dims, calibration, some, &loss_after);
  EXPECT_LT(loss_after, 0.8 * loss_before);
  ASSERT_EQ(w.size(), dims);
  EXPECT_NEAR(w.mean(), 1.0, 1e-9);
  EXPECT_GT(w(0), w.tail(dims - 1).maxCoeff());  // the identity dimension gains most
}

class ReidNetworkFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("csrd_reid_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    const auto src = default_reid_network_path("csrd2");
    std::filesystem::copy_file(src, dir_ / "net.onnx");
    std::filesystem::copy_file(std::filesystem::path(src).replace_extension(".json"),
                               dir_ / "net.json");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(ReidNetworkFiles, MissingFileNamesIt) {
  const std::string e = expect_input_error([&] { ReidNetwork::load(dir_ / "nothing.onnx"); });
  EXPECT_NE(e.find("nothing.onnx"), std::string::npos) << e;
  EXPECT_NE(e.find("train_reid.py"), std::string::npos) << e;
  std::filesystem::remove(dir_ / "net.json");
  const std::string c = expect_input_error([&] { ReidNetwork::load(dir_ / "net.onnx"); });
  EXPECT_NE(c.find("net.json"), std::string::npos) << c;
}

TEST_F(ReidNetworkFiles, CorruptBytesAreRefusedByTheChecksum) {
  std::string bytes = read_file_bytes(dir_ / "net.onnx");
  bytes[bytes.size() / 2] ^= 0x5a;
  std::ofstream(dir_ / "net.onnx", std::ios::binary) << bytes;
  const std::string e = expect_input_error([&] { ReidNetwork::load(dir_ / "net.onnx"); });
  EXPECT_NE(e.find("net.onnx"), std::string::npos) << e;
  EXPECT_NE(e.find("SHA-256"), std::string::npos) << e;
}

TEST_F(ReidNetworkFiles, BytesOpenCvCannotRunAreRefused) {
  // A file that matches its card but is no network (truncated, then the card updated).
  std::string bytes = read_file_bytes(dir_ / "net.onnx").substr(0, 3000);
  std::ofstream(dir_ / "net.onnx", std::ios::binary) << bytes;
  Json card = read_json_file(dir_ / "net.json");
  card["onnx_sha256"] = sha256_hex(bytes);
  write_json_atomic(dir_ / "net.json", card);
  const std::string e = expect_input_error([&] { ReidNetwork::load(dir_ / "net.onnx"); });
  EXPECT_NE(e.find("net.onnx"), std::string::npos) << e;
  EXPECT_NE(e.find("OpenCV DNN"), std::string::npos) << e;
}

TEST_F(ReidNetworkFiles, InputNormalisationComesFromTheCard) {
  const Json card = read_json_file(dir_ / "net.json");
  ASSERT_TRUE(card["input"].contains("mean")) << "the shipped network normalises in csrd";
  const std::vector<BgrImage> crops =
      fixture_crops(read_json_file(kFixture / "torch_embeddings.json"));
  const VecX normalised = shipped().embed_crops(crops)[0];
  // Without the card's mean and std the same bytes see other numbers.
  Json raw = card;
  raw["input"].erase("mean");
  raw["input"].erase("std");
  write_json_atomic(dir_ / "net.json", raw);
  const VecX unnormalised = ReidNetwork::load(dir_ / "net.onnx").embed_crops(crops)[0];
  EXPECT_GT((normalised - unnormalised).cwiseAbs().maxCoeff(), 1e-3);

  const auto refused = [&](const std::function<void(Json&)>& edit, const std::string& field) {
    Json bad = card;
    edit(bad);
    write_json_atomic(dir_ / "net.json", bad);
    const std::string e = expect_input_error([&] { ReidNetwork::load(dir_ / "net.onnx"); });
    EXPECT_NE(e.find("net.json"), std::string::npos) << e;
    EXPECT_NE(e.find(field), std::string::npos) << e;
  };
  refused([](Json& c) { c["input"].erase("std"); }, "std");
  refused([](Json& c) { c["input"]["std"][1] = 0.0; }, "std");
  refused([](Json& c) { c["input"]["mean"] = Json::array({112.0, 116.0}); }, "mean");
}

TEST_F(ReidNetworkFiles, ParamsNamingAMissingNetworkFail) {
  Json params = read_json_file(default_tuned_params_path("csrd2"));
  ASSERT_TRUE(params.contains("cnn"));
  params.erase("facing");  // only the re-id network lies beside the copy
  params["cnn"]["network"] = "absent.onnx";
  write_json_atomic(dir_ / "params.json", params);
  const std::string e = expect_input_error([&] { read_tuned_params(dir_ / "params.json"); });
  EXPECT_NE(e.find("absent.onnx"), std::string::npos) << e;
  params["cnn"]["network"] = "net.onnx";
  write_json_atomic(dir_ / "params.json", params);
  const TunedParams t = read_tuned_params(dir_ / "params.json");
  ASSERT_TRUE(t.reid_network);
  EXPECT_EQ(t.cnn_selfsup_weights.size(), t.reid_network->dims());
}

}  // namespace
}  // namespace csrd
