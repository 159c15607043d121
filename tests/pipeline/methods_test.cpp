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
  EXPECT_EQ(rigid.params.min_similarity, 0.11);
  EXPECT_EQ(rigid.params.consensus_min_similarity, 0.12);
  EXPECT_EQ(rigid.params.estimator, PoseEstimator::kRigidConsensus);
  EXPECT_FALSE(rigid.params.pose_tree);
  const MethodSpec tree = method_spec("csrd-rigid-tree", t);
  EXPECT_TRUE(tree.params.pose_tree);
  EXPECT_EQ(tree.params.consensus_radius_m, rigid.params.consensus_radius_m);
  EXPECT_EQ(tree.name, "csrd-rigid-tree");
  EXPECT_NE(tree.description, rigid.description);
  const MethodSpec noself = method_spec("bevsee-noselfsup", t);
  EXPECT_EQ(noself.params.max_angle_deg, 31);
  const MethodSpec oracle = method_spec("oracle-ids", t);
  EXPECT_EQ(oracle.appearance, AppearanceMode::kOracleIds);
  EXPECT_EQ(oracle.params.max_angle_deg, 180);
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

}  // namespace
}  // namespace csrd
