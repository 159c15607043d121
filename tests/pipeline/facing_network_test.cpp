// The facing network as csrd runs it: OpenCV DNN against the torch outputs the training
// script recorded for the shipped ONNX file (tests/data/facing/), the fusion of its reading
// with LocoNet's yaw (analytic cases), the -facing methods' observations, and the errors for
// a missing network.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "core/geometry.h"
#include "core/json_io.h"
#include "pipeline/facing_network.h"
#include "pipeline/methods.h"
#include "pipeline/pipeline.h"

namespace csrd {
namespace {

const std::filesystem::path kFixture = std::filesystem::path(CSRD_TEST_DATA_DIR) / "facing";

const FacingNetwork& shipped() {
  static const FacingNetwork net = FacingNetwork::load(default_facing_network_path("csrd2"));
  return net;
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

// Angles compared on the circle (180 and -180 are one yaw).
void expect_yaw(double got_deg, double want_deg, double tolerance_deg) {
  EXPECT_NEAR(wrap_deg(got_deg - want_deg), 0.0, tolerance_deg) << got_deg << " vs " << want_deg;
}

Vec2 unit(double deg) { return Vec2(std::cos(deg_to_rad(deg)), std::sin(deg_to_rad(deg))); }

TEST(FacingNetwork, OpenCvMatchesTorchOnTheFixture) {
  const Json fixture = read_json_file(kFixture / "torch_facing.json");
  // The fixture was written with the shipped network: a retrained network needs a new one.
  ASSERT_EQ(fixture["onnx_sha256"].get<std::string>(),
            shipped().card()["onnx_sha256"].get<std::string>());
  std::vector<BgrImage> crops;
  for (const auto& name : fixture["crops"])
    crops.push_back(read_bgr_image(kFixture / name.get<std::string>()));
  ASSERT_GE(crops.size(), 2u);
  const std::vector<Vec2> got = shipped().facing_of_crops(crops);
  ASSERT_EQ(got.size(), crops.size());
  for (size_t i = 0; i < crops.size(); ++i) {
    EXPECT_NEAR(got[i].x(), fixture["facing"][i][0].get<double>(), 1e-5) << i;
    EXPECT_NEAR(got[i].y(), fixture["facing"][i][1].get<double>(), 1e-5) << i;
  }
  // Alone, one at a time: the same numbers as in the batch.
  for (size_t i = 0; i < crops.size(); ++i)
    EXPECT_EQ(shipped().facing_of_crops({crops[i]}).front(), got[i]) << i;
}

TEST(FacingNetwork, CardRecordsHeldOutErrorsBetterThanChance) {
  const Json& card = shipped().card();
  // Guessing gives a median error of 90 degrees; the shipped network must do far better.
  EXPECT_LT(card["held_out"]["median_error_deg"].get<double>(), 45.0);
  EXPECT_GT(card["held_out"]["crops"].get<int>(), 1000);
  EXPECT_FALSE(card["training"]["quick"].get<bool>());
}

TEST(FacingNetwork, MissingFileAndForeignCardAreInputErrors) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "csrd_facing_network_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string e = expect_input_error([&] { FacingNetwork::load(dir / "nothing.onnx"); });
  EXPECT_NE(e.find("nothing.onnx"), std::string::npos) << e;
  EXPECT_NE(e.find("train_facing.py"), std::string::npos) << e;
  // The re-id network's files under a facing network's name: its card is not a facing card.
  const auto reid = default_reid_network_path("csrd2");
  std::filesystem::copy_file(reid, dir / "net.onnx");
  std::filesystem::copy_file(std::filesystem::path(reid).replace_extension(".json"),
                             dir / "net.json");
  const std::string c = expect_input_error([&] { FacingNetwork::load(dir / "net.onnx"); });
  EXPECT_NE(c.find("net.json"), std::string::npos) << c;
  EXPECT_NE(c.find("csrd-facing-card 1"), std::string::npos) << c;
  // A parameters file naming a facing network that is not there.
  Json params = read_json_file(default_tuned_params_path("csrd2"));
  params.erase("cnn");  // only the facing network is under test
  params["facing"] = {{"network", "absent.onnx"}};
  write_json_atomic(dir / "params.json", params);
  const std::string p = expect_input_error([&] { read_tuned_params(dir / "params.json"); });
  EXPECT_NE(p.find("absent.onnx"), std::string::npos) << p;
  std::filesystem::remove_all(dir);
}

TEST(FusedYaw, TurnsTheCropFacingIntoTheEgoFrame) {
  // A person 5 m ahead of the camera: the camera lies at 180 degrees from them.
  BevPoint ahead{5, 0, 180};
  expect_yaw(fused_yaw_deg(ahead, unit(0), 1.0), 180.0, 1e-9);  // both: facing the camera
  // The crop alone (LocoNet's weight is 1, the crop's 1000): the right side towards the
  // camera, so facing ego -y.
  expect_yaw(fused_yaw_deg({5, 0, 0}, 1000 * unit(90), 1.0), -90.0, 0.1);
  // A person 3 m to the left (ego y): the camera lies at -90 degrees from them.
  expect_yaw(fused_yaw_deg({0, 3, -90}, unit(0), 1.0), -90.0, 1e-9);
  // LocoNet 90 degrees from the crop: the mean lies halfway.
  expect_yaw(fused_yaw_deg({5, 0, 90}, unit(0), 1.0), 135.0, 1e-9);
  // The crop's vector counts by its length: half as long, less than halfway.
  expect_yaw(fused_yaw_deg({5, 0, 90}, 0.5 * unit(0), 1.0), rad_to_deg(std::atan2(1.0, -0.5)),
             1e-9);
  // ... and by the weight: the same as a vector twice as long.
  expect_yaw(fused_yaw_deg({5, 0, 90}, 0.5 * unit(0), 2.0), 135.0, 1e-9);
  // Weight 0 or opposite vectors: LocoNet's yaw unchanged.
  EXPECT_DOUBLE_EQ(fused_yaw_deg({5, 0, 37}, unit(20), 0.0), 37.0);
  EXPECT_DOUBLE_EQ(fused_yaw_deg({5, 0, 0}, unit(0), 1.0), 0.0);
}

TEST(FacingMethods, OnlyTheFacingMethodsReadTheCropFacing) {
  TunedParams tuned = read_tuned_params(default_tuned_params_path("csrd2"));
  ASSERT_TRUE(tuned.facing_network);
  std::vector<ViewFeatures> views(2);
  views[0].view = 1;
  views[1].view = 2;
  views[0].points = {{4, 1, 10}, {6, -2, -170}};
  views[1].points = {{3, 0, 45}};
  views[0].crop_facing = {unit(0), 0.5 * unit(90)};
  views[1].crop_facing = {unit(180)};
  for (auto& v : views)
    for (size_t i = 0; i < v.points.size(); ++i) v.reid.push_back(VecX::Ones(4));
  const MethodSpec plain = method_spec("bevsee-cnn", tuned);
  const MethodSpec facing = method_spec("bevsee-cnn-facing", tuned);
  EXPECT_FALSE(plain.params.observation.crop_facing);
  EXPECT_TRUE(facing.params.observation.crop_facing);
  const FrameObservation a = make_observation(1, views, plain, tuned, nullptr);
  const FrameObservation b = make_observation(1, views, facing, tuned, nullptr);
  for (size_t v = 0; v < views.size(); ++v)
    for (size_t i = 0; i < views[v].points.size(); ++i) {
      EXPECT_EQ(a.views[v].points[i].yaw_deg, views[v].points[i].yaw_deg);
      EXPECT_EQ(b.views[v].points[i].yaw_deg,
                fused_yaw_deg(views[v].points[i], views[v].crop_facing[i],
                              facing.params.observation.crop_facing_weight));
      EXPECT_EQ(b.views[v].points[i].x, views[v].points[i].x);
    }
  EXPECT_NE(b.views[0].points[0].yaw_deg, a.views[0].points[0].yaw_deg);
  EXPECT_EQ(a.sim(0, 1), b.sim(0, 1));  // the appearance is the base's
  // Without the network, a -facing method is a clear error and its base still runs.
  tuned.facing_network.reset();
  const std::string e = expect_input_error([&] { method_spec("bevsee-cnn-facing", tuned); });
  EXPECT_NE(e.find("facing network"), std::string::npos) << e;
  EXPECT_NO_THROW(method_spec("bevsee-cnn", tuned));
}

}  // namespace
}  // namespace csrd
