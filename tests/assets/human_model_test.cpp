#include "assets/human_model.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.h"

namespace csrd {
namespace {

namespace fs = std::filesystem;

fs::path shipped(const std::string& name) { return shipped_humans_dir() / name; }

// A scratch folder per test holding edited copies of a shipped file.
class BrokenFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("csrd_assets_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ifstream in(shipped("human_slim_short.gltf"));
    json_ = nlohmann::json::parse(in);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path write(const nlohmann::json& j, bool with_bin = true) {
    const fs::path p = dir_ / "human_slim_short.gltf";
    std::ofstream(p) << j.dump(1);
    if (with_bin) fs::copy_file(shipped("human_slim_short.bin"), dir_ / "human_slim_short.bin");
    return p;
  }
  // Runs the loader and returns the InputError it must throw.
  static InputError load_error(const fs::path& p) {
    try {
      HumanModel::load_gltf(p);
    } catch (const InputError& e) {
      return e;
    }
    ADD_FAILURE() << "no InputError for " << p;
    return InputError("", "", "");
  }
  fs::path dir_;
  nlohmann::json json_;
};

TEST(HumanModel, ShippedFilesLoad) {
  const auto models = load_shipped_humans();
  ASSERT_EQ(models.size(), shipped_human_files().size());
  for (const auto& m : models) {
    SCOPED_TRACE(m.name());
    EXPECT_GT(m.num_triangles(), 5000u);
    EXPECT_EQ(m.normals().size(), m.num_vertices());
    EXPECT_EQ(m.uvs().size(), m.num_vertices());
    EXPECT_GT(m.rest_height_m(), 1.6);
    EXPECT_LT(m.rest_height_m(), 1.9);
    // Body frame: soles on the ground, feet around the origin, up is +z.
    float lo = 1e9f;
    for (const auto& p : m.positions()) lo = std::min(lo, p.z());
    EXPECT_NEAR(lo, 0.0, 1e-5);
    EXPECT_NEAR(m.rest_joint(kMxHead).x(), 0.0, 0.05);
    EXPECT_GT(m.rest_joint(kMxHead).z(), 1.4);
    EXPECT_GT(m.rest_joint(kMxLeftUpLeg).y(), 0.05);  // the person's left is +y
    EXPECT_GT(m.rest_joint(kMxLeftToeBase).x(), m.rest_joint(kMxLeftFoot).x());  // toes forward
    // Every body part is present and named after its material.
    std::set<BodyPart> parts;
    for (const auto& s : m.surfaces()) parts.insert(s.part);
    for (BodyPart p :
         {BodyPart::kSkin, BodyPart::kHair, BodyPart::kUpper, BodyPart::kLower, BodyPart::kShoes,
          BodyPart::kEyes, BodyPart::kHat, BodyPart::kBag, BodyPart::kTrim}) {
      EXPECT_TRUE(parts.count(p)) << body_part_name(p);
    }
    // Front and back differ: the garment trim lies on the chest (+x), facing forward, and
    // the face's fixed-colour details (whites of the eyes, lips) sit on the front of the head.
    size_t trim = 0, face_details = 0;
    for (size_t t = 0; t < m.num_triangles(); ++t) {
      const HumanSurface& s = m.surfaces()[m.triangle_surface()[t]];
      Eigen::Vector3f c = Eigen::Vector3f::Zero(), n = Eigen::Vector3f::Zero();
      for (int k = 0; k < 3; ++k) {
        c += m.positions()[m.indices()[3 * t + k]] / 3.0f;
        n += m.normals()[m.indices()[3 * t + k]];
      }
      if (s.part == BodyPart::kTrim) {
        ++trim;
        ASSERT_GT(c.x(), 0.04f) << "trim triangle behind the chest";
        ASSERT_GT(c.z(), 0.85f);
        ASSERT_LT(c.z(), 1.5f);
      }
      if (s.part == BodyPart::kOther) {
        ++face_details;
        ASSERT_GT(c.x(), 0.05f) << "face detail behind the face";
        ASSERT_GT(c.z(), 1.5f);
      }
    }
    EXPECT_GT(trim, 100u);
    EXPECT_GT(face_details, 100u);
    for (size_t v = 0; v < m.num_vertices(); ++v) {
      const auto& w = m.skin_weights()[v];
      ASSERT_NEAR(w[0] + w[1] + w[2] + w[3], 1.0, 1e-5);
    }
  }
}

TEST(HumanModel, BodyPartNames) {
  EXPECT_EQ(body_part_from_name("Skin"), BodyPart::kSkin);
  EXPECT_EQ(body_part_from_name("Ch31_Hair"), BodyPart::kHair);
  EXPECT_EQ(body_part_from_name("TShirt"), BodyPart::kUpper);
  EXPECT_EQ(body_part_from_name("Jacket_mat"), BodyPart::kUpper);
  EXPECT_EQ(body_part_from_name("SkinnyJeans"), BodyPart::kLower);
  EXPECT_EQ(body_part_from_name("skirt"), BodyPart::kLower);
  EXPECT_EQ(body_part_from_name("Shoes"), BodyPart::kShoes);
  EXPECT_EQ(body_part_from_name("Eyelashes"), BodyPart::kEyes);
  EXPECT_EQ(body_part_from_name("BaseballHat"), BodyPart::kHat);
  EXPECT_EQ(body_part_from_name("Backpack"), BodyPart::kBag);
  EXPECT_EQ(body_part_from_name("Shirt_Collar"), BodyPart::kTrim);  // before "shirt"
  EXPECT_EQ(body_part_from_name("zipper"), BodyPart::kTrim);
  EXPECT_EQ(body_part_from_name("sclera"), BodyPart::kOther);
  EXPECT_EQ(body_part_from_name("Belt"), BodyPart::kOther);
  EXPECT_EQ(strip_joint_prefix("mixamorig:LeftArm"), "LeftArm");
  EXPECT_EQ(strip_joint_prefix("mixamorig1:LeftArm"), "LeftArm");
  EXPECT_EQ(strip_joint_prefix("LeftArm"), "LeftArm");
  EXPECT_EQ(mixamo_joint_from_name("mixamorig:HeadTop_End"), kMxHeadTopEnd);
  EXPECT_FALSE(mixamo_joint_from_name("LeftHandIndex1").has_value());
}

TEST_F(BrokenFiles, MissingFile) {
  const InputError e = load_error(dir_ / "nope.gltf");
  EXPECT_EQ(e.file(), (dir_ / "nope.gltf").string());
  EXPECT_NE(std::string(e.what()).find("not found"), std::string::npos) << e.what();
}

TEST_F(BrokenFiles, InvalidGltf) {
  const fs::path p = dir_ / "bad.gltf";
  std::ofstream(p) << "{ this is not json";
  const InputError e = load_error(p);
  EXPECT_EQ(e.file(), p.string());
  EXPECT_NE(std::string(e.what()).find("invalid glTF"), std::string::npos) << e.what();
}

TEST_F(BrokenFiles, MissingBuffer) {
  const fs::path p = write(json_, /*with_bin=*/false);
  const InputError e = load_error(p);
  EXPECT_EQ(e.file(), p.string());
  EXPECT_EQ(e.field(), "buffers");
  EXPECT_NE(std::string(e.what()).find("human_slim_short.bin"), std::string::npos) << e.what();
}

TEST_F(BrokenFiles, NoSkin) {
  json_.erase("skins");
  for (auto& n : json_["nodes"]) n.erase("skin");
  const InputError e = load_error(write(json_));
  EXPECT_EQ(e.field(), "skins");
  EXPECT_NE(std::string(e.what()).find("no skin"), std::string::npos) << e.what();
}

TEST_F(BrokenFiles, MissingJointIsNamed) {
  for (auto& n : json_["nodes"]) {
    if (n["name"] == "mixamorig:LeftForeArm") n["name"] = "mixamorig:LeftElbowBone";
  }
  const InputError e = load_error(write(json_));
  EXPECT_NE(std::string(e.what()).find("missing required joints: LeftForeArm"), std::string::npos)
      << e.what();
}

TEST_F(BrokenFiles, MoreThanFourInfluences) {
  auto& prim = json_["meshes"][0]["primitives"][0];
  prim["attributes"]["JOINTS_1"] = prim["attributes"]["JOINTS_0"];
  prim["attributes"]["WEIGHTS_1"] = prim["attributes"]["WEIGHTS_0"];
  const InputError e = load_error(write(json_));
  EXPECT_NE(std::string(e.what()).find("more than 4"), std::string::npos) << e.what();
}

TEST_F(BrokenFiles, NonTrianglesRejected) {
  json_["meshes"][0]["primitives"][0]["mode"] = 1;  // lines
  const InputError e = load_error(write(json_));
  EXPECT_NE(std::string(e.what()).find("triangle"), std::string::npos) << e.what();
}

TEST_F(BrokenFiles, MissingNormalsAreComputed) {
  for (auto& prim : json_["meshes"][0]["primitives"]) prim["attributes"].erase("NORMAL");
  const HumanModel m = HumanModel::load_gltf(write(json_));
  const HumanModel ref = HumanModel::load_gltf(shipped("human_slim_short.gltf"));
  ASSERT_EQ(m.num_vertices(), ref.num_vertices());
  double agree = 0;
  for (size_t v = 0; v < m.num_vertices(); ++v) {
    EXPECT_NEAR(m.normals()[v].norm(), 1.0, 1e-4);
    agree += m.normals()[v].dot(ref.normals()[v]) > 0.8 ? 1 : 0;
  }
  EXPECT_GT(agree / m.num_vertices(), 0.9);  // seams differ, the rest matches
}

TEST_F(BrokenFiles, JointNamesWithoutPrefixAndCentimetersAndFacingMinusZ) {
  for (auto& n : json_["nodes"]) {
    std::string name = n["name"];
    if (name.rfind("mixamorig:", 0) == 0) n["name"] = name.substr(10);
  }
  // Wrap everything in an armature node that turns the model around and uses cm.
  const int root = static_cast<int>(json_["nodes"].size());
  json_["nodes"].push_back({{"name", "Armature"},
                            {"rotation", {0.0, 1.0, 0.0, 0.0}},  // 180 degrees about Y
                            {"scale", {100.0, 100.0, 100.0}},
                            {"children", json_["scenes"][0]["nodes"]}});
  json_["scenes"][0]["nodes"] = {root};
  const HumanModel m = HumanModel::load_gltf(write(json_));
  const HumanModel ref = HumanModel::load_gltf(shipped("human_slim_short.gltf"));
  EXPECT_NEAR(m.rest_height_m(), ref.rest_height_m(), 1e-4);
  for (int j = 0; j < kNumMixamoJoints; ++j) {
    EXPECT_LT((m.rest_joint(MixamoJoint(j)) - ref.rest_joint(MixamoJoint(j))).norm(), 1e-4)
        << mixamo_joint_names()[j];
  }
}

}  // namespace
}  // namespace csrd
