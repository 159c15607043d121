// The method registry: derived methods inherit their base's parameters and gates and
// change only what their entry sets; a missing model is an InputError naming the method.
#include "pipeline/methods.h"

#include <gtest/gtest.h>

#include <set>

#include "core/error.h"

namespace csrd {
namespace {

// Every gate distinct, so the test sees which one a method took.
TunedParams distinct_gates() {
  TunedParams t;
  t.min_similarity = 0.11, t.max_angle_deg = 31;
  t.consensus_min_similarity = 0.12;
  t.selfsup_min_similarity = 0.13, t.selfsup_max_angle_deg = 32;
  t.reid_min_similarity = 0.14, t.reid_max_angle_deg = 33;
  t.reid_rigid_min_similarity = 0.15, t.reid_rigid_consensus_min_similarity = 0.16;
  t.reid_rigid_match_similarity_weight_m = 2.5, t.reid_rigid_multiview_min_similarity = 0.17;
  t.cnn_min_similarity = 0.18, t.cnn_max_angle_deg = 34;
  t.cnn_selfsup_min_similarity = 0.19, t.cnn_selfsup_max_angle_deg = 35;
  return t;
}

TEST(Methods, NamesAreUniqueAndBasesComeFirst) {
  std::set<std::string> seen;
  for (const MethodDefinition& d : method_definitions()) {
    EXPECT_TRUE(seen.insert(d.name).second) << d.name;
    EXPECT_TRUE(d.base.empty() || seen.count(d.base)) << d.name << " extends " << d.base;
    EXPECT_FALSE(d.description.empty()) << d.name;
  }
  EXPECT_EQ(method_names().size(), method_definitions().size());
  EXPECT_EQ(method_names().front(), "bevsee");
}

TEST(Methods, DerivedMethodsInheritGatesAndParameters) {
  const TunedParams t = distinct_gates();  // no models: only methods that need none
  const MethodSpec rigid = method_spec("csrd-rigid", t);
  EXPECT_EQ(rigid.appearance, AppearanceMode::kHistogram);
  EXPECT_EQ(rigid.params.matching.min_similarity, 0.11);
  EXPECT_EQ(rigid.params.pose.consensus_min_similarity, 0.12);
  EXPECT_EQ(rigid.params.pose.estimator, PoseEstimator::kRigidConsensus);
  EXPECT_FALSE(rigid.params.pose.pose_tree);
  const MethodSpec tree = method_spec("csrd-rigid-tree", t);
  EXPECT_TRUE(tree.params.pose.pose_tree);
  EXPECT_EQ(tree.params.pose.consensus_radius_m, rigid.params.pose.consensus_radius_m);
  EXPECT_EQ(tree.name, "csrd-rigid-tree");
  EXPECT_NE(tree.description, rigid.description);
  const MethodSpec noself = method_spec("bevsee-noselfsup", t);
  EXPECT_EQ(noself.params.matching.max_angle_deg, 31);
  const MethodSpec oracle = method_spec("oracle-ids", t);
  EXPECT_EQ(oracle.appearance, AppearanceMode::kOracleIds);
  EXPECT_EQ(oracle.params.matching.max_angle_deg, 180);
}

TEST(Methods, MissingModelsAreNamedErrors) {
  const TunedParams none = distinct_gates();
  for (const char* name : {"bevsee", "bevsee-max", "bevsee-cnn", "bevsee-hist", "bevsee-reid",
                           "csrd-reid", "csrd-ray", "csrd-ray-cnn"}) {
    try {
      method_spec(name, none);
      ADD_FAILURE() << name << " ran without its model";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
      EXPECT_EQ(e.field(), "--method");
    }
  }
  try {
    find_method("csrd-fast", "--methods");
    ADD_FAILURE() << "unknown method accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "--methods");
    EXPECT_NE(std::string(e.what()).find("csrd-ray-cnn"), std::string::npos) << e.what();
  }
}

// Parses `entries` (the "methods" array) as a registry file; the error text ("" if none).
std::string registry_error(const std::string& entries) {
  try {
    parse_method_definitions(
        Json::parse(R"({"format": "csrd-methods 1", "methods": )" + entries + "}"), "m.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Methods, ARegistryEntryDefinesAMethod) {
  const auto defs = parse_method_definitions(Json::parse(R"({"format": "csrd-methods 1",
    "methods": [
      {"name": "a", "description": "base"},
      {"name": "b", "base": "a", "description": "derived", "gates": "histogram",
       "params": {"pose": {"estimator": "rigid_consensus", "consensus_radius_m": 1.75},
                  "ray_noise": {"enabled": true, "floor_m": 0.3}},
       "chosen": {"pose/consensus_radius_m": "by hand", "ray_noise/floor_m": "by hand too"}}]})"),
                                             "m.json");
  ASSERT_EQ(defs.size(), 2u);
  EXPECT_EQ(defs[1].base, "a");
  EXPECT_EQ(defs[1].gates, MethodGates::kHistogram);
  EXPECT_EQ(defs[1].chosen.at("ray_noise/floor_m"), "by hand too");
  EXPECT_EQ(registry_error(R"([{"name": "a", "description": "x"}])"), "");
}

TEST(Methods, MalformedRegistryEntriesNameTheMethodAndField) {
  auto expect = [](const std::string& entries, const std::string& a, const std::string& b) {
    const std::string e = registry_error(entries);
    EXPECT_NE(e.find(a), std::string::npos) << e;
    EXPECT_NE(e.find(b), std::string::npos) << e;
    EXPECT_NE(e.find("m.json"), std::string::npos) << e;
  };
  expect(R"([{"name": "a", "description": "x", "params": {"pose": {"consensus_radius": 2}}}])",
         "/methods/0/params/pose/consensus_radius", "unknown registration parameter");
  expect(R"([{"name": "a", "description": "x", "params": {"consensus_radius_m": 2}}])",
         "/methods/0/params/consensus_radius_m", "pose/consensus_radius_m");
  expect(R"([{"name": "a", "description": "x", "params": {"ray_noise": {"flor_m": 2}}}])",
         "ray_noise/flor_m", "unknown registration parameter");
  expect(R"([{"name": "a", "description": "x", "params": {"pose": {"estimator": "ransac"}}}])",
         "/methods/0/params/pose/estimator", "rigid_consensus");
  // Values are checked by the stage's own check().
  expect(R"([{"name": "a", "description": "x", "params": {"matching": {"max_angle_deg": 270}},
              "chosen": {"matching/max_angle_deg": "x"}}])",
         "/methods/0/params", "matching/max_angle_deg must be in [0, 180]");
  expect(R"([{"name": "a", "description": "x", "params": {"refinement": {"sigma_pos_m": 0}},
              "chosen": {"refinement/sigma_pos_m": "x"}}])",
         "/methods/0/params", "refinement/sigma_pos_m must be > 0");
  expect(R"([{"name": "a", "description": "x", "params": {"pose": {"top_k": 2.5}},
              "chosen": {"pose/top_k": "x"}}])",
         "/methods/0/params/pose/top_k", "integer");
  expect(R"([{"name": "b", "base": "a", "description": "x"}, {"name": "a", "description": "y"}])",
         "/methods/0/base", "not defined before it");
  expect(R"([{"name": "a", "description": "x"}, {"name": "a", "description": "y"}])",
         "/methods/1/name", "defined twice");
  expect(R"([{"name": "a", "description": "x", "gates": "magic"}])", "/methods/0/gates",
         "cnn_selfsupervised");
  // A tuned number needs the note saying how it was chosen; a note needs its value.
  expect(R"([{"name": "a", "description": "x", "params": {"pose": {"wearer_radius_m": 1.2}}}])",
         "pose/wearer_radius_m", "chosen");
  expect(R"([{"name": "a", "description": "x", "chosen": {"pose/wearer_radius_m": "x"}}])",
         "/methods/0/chosen/pose/wearer_radius_m", "not among params");
  expect(R"([{"name": "a", "description": "x", "colour": "red"}])", "/methods/0/colour",
         "unknown field");
}

TEST(Methods, TheShippedRegistryNotesEveryTunedValue) {
  // csrd-rigid's radius (say) comes from the registry, with its provenance beside it.
  const TunedParams t = distinct_gates();
  const MethodDefinition& rigid = find_method("csrd-rigid");
  EXPECT_EQ(method_spec("csrd-rigid", t).params.pose.consensus_radius_m,
            rigid.params.at("pose").at("consensus_radius_m").get<double>());
  EXPECT_NE(rigid.chosen.at("pose/consensus_radius_m").find("train split"), std::string::npos);
  const MethodDefinition& ray = find_method("csrd-ray");
  EXPECT_EQ(ray.chosen.size(), 5u);
  // Every numeric override of every method carries a note (parse_method_definitions
  // refuses the file otherwise; this checks the shipped one loaded with them).
  size_t notes = 0;
  for (const MethodDefinition& d : method_definitions()) notes += d.chosen.size();
  EXPECT_GE(notes, 14u);
}

}  // namespace
}  // namespace csrd
