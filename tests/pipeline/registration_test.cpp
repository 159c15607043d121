// SAM, registration, split, appearance on synthetic observations.
#include <gtest/gtest.h>

#include <set>

#include "core/geometry.h"
#include "pipeline/appearance.h"
#include "pipeline/registration.h"
#include "pipeline/sam.h"

namespace csrd {
namespace {

TEST(Sam, TopKPairsGreedyOneToOne) {
  MatX s(3, 3);
  s << 0.9, 0.8, 0.1,  //
      0.85, 0.2, 0.3,  //
      0.1, 0.7, 0.6;
  const auto p = top_k_pairs(s, 3);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0].ref, 0);
  EXPECT_EQ(p[0].unr, 0);
  EXPECT_EQ(p[1].ref, 2);  // (0,1) and (1,0) use taken rows / cols
  EXPECT_EQ(p[1].unr, 1);
  EXPECT_EQ(p[2].ref, 1);
  EXPECT_EQ(p[2].unr, 2);
  EXPECT_EQ(top_k_pairs(s, 1).size(), 1u);
}

TEST(Sam, PoseFromPairMapsTheSubjectOntoItself) {
  const RelativePose truth{3.0, -2.0, 120.0};
  const BevPoint unr{5.0, 1.0, 30.0};
  const BevPoint ref = transform_point(truth, unr);
  const RelativePose t = pose_from_pair(ref, unr);
  EXPECT_NEAR(t.x, 3.0, 1e-9);
  EXPECT_NEAR(t.y, -2.0, 1e-9);
  EXPECT_NEAR(t.yaw_deg, 120.0, 1e-9);
  EXPECT_NEAR(camera_loss({t}, truth), 0.0, 1e-9);
}

TEST(Sam, CentroidMaxRandomSelection) {
  std::vector<RelativePose> c = {{10, 10, 0}, {0, 0, 0}, {0.5, 0, 0}, {0, 0.5, 0}};
  Rng rng(1);
  EXPECT_EQ(select_candidate(c, CameraSelection::kMax, rng), 0);
  EXPECT_NE(select_candidate(c, CameraSelection::kCentroid, rng), 0);
  const int r = select_candidate(c, CameraSelection::kRandom, rng);
  EXPECT_GE(r, 0);
  EXPECT_LT(r, 4);
}

// A frame with two views of the same people; LocoNet noise as given.
FrameObservation synthetic_frame(const RelativePose& truth, double noise_m, double noise_deg,
                                 uint64_t seed, int people = 8) {
  Rng rng(seed);
  FrameObservation obs;
  obs.views = {{1, {}}, {2, {}}};
  const double c = std::cos(deg_to_rad(truth.yaw_deg)), s = std::sin(deg_to_rad(truth.yaw_deg));
  for (int i = 0; i < people; ++i) {
    const BevPoint ref{rng.uniform(2, 14), rng.uniform(-6, 6), rng.uniform(-180, 180)};
    // unr = truth^-1 * ref
    const double dx = ref.x - truth.x, dy = ref.y - truth.y;
    BevPoint unr{c * dx + s * dy, -s * dx + c * dy, wrap_deg(ref.yaw_deg - truth.yaw_deg)};
    auto noisy = [&](BevPoint p) {
      return BevPoint{p.x + rng.normal(0, noise_m), p.y + rng.normal(0, noise_m),
                      wrap_deg(p.yaw_deg + rng.normal(0, noise_deg))};
    };
    obs.views[0].points.push_back(noisy(ref));
    obs.views[1].points.push_back(noisy(unr));
  }
  // Similarity: high on the diagonal, with one confusing off-diagonal pair.
  MatX sim = MatX::Constant(people, people, 0.2);
  sim.diagonal().setConstant(0.8);
  sim(0, 1) = 0.95;
  obs.similarity[{0, 1}] = sim;
  return obs;
}

TEST(Registration, TwoViewsRecoverCameraAndSubjects) {
  const RelativePose truth{6.0, 4.0, -150.0};
  const FrameObservation obs = synthetic_frame(truth, 0.0, 0.0, 3);
  RegistrationParams p;
  p.matching.min_similarity = 0.5;
  const FrameRegistration r = register_frame(obs, p);
  ASSERT_EQ(r.cameras.count(2), 1u);
  EXPECT_NEAR(r.cameras.at(2).x, truth.x, 1e-6);
  EXPECT_NEAR(r.cameras.at(2).yaw_deg, truth.yaw_deg, 1e-6);
  int pairs = 0;
  for (const auto& s : r.subjects) {
    if (s.members.size() == 2) {
      ++pairs;
      EXPECT_EQ(s.members[0].view, 1);  // reference first
      EXPECT_EQ(s.members[0].index, s.members[1].index);
    }
  }
  // The confusing (0, 1) pair is more similar but fails the 2 m gate: all 8 match.
  EXPECT_EQ(pairs, 8);
}

TEST(Registration, ConsensusBeatsSamUnderYawNoise) {
  double err_sam = 0, err_cons = 0;
  for (uint64_t seed = 0; seed < 30; ++seed) {
    const RelativePose truth{5.0, -3.0, 70.0};
    const FrameObservation obs = synthetic_frame(truth, 0.3, 15.0, seed, 10);
    RegistrationParams p;
    p.matching.min_similarity = 0.5;
    const auto a = register_frame(obs, p).cameras.at(2);
    p.pose.estimator = PoseEstimator::kConsensus;
    const auto b = register_frame(obs, p).cameras.at(2);
    err_sam += std::hypot(a.x - truth.x, a.y - truth.y);
    err_cons += std::hypot(b.x - truth.x, b.y - truth.y);
  }
  EXPECT_LT(err_cons, 0.6 * err_sam);
}

// Positions exact, yaws off by up to 40 degrees: the two-pair rigid fits take the
// rotation from the positions, so csrd-rigid recovers the pose exactly; single-pair
// hypotheses (whose rotation is a yaw difference) need the refinement to get close.
TEST(Registration, RigidConsensusTakesTheRotationFromPositions) {
  double err_cons = 0, err_rigid = 0;
  for (uint64_t seed = 0; seed < 20; ++seed) {
    const RelativePose truth{4.0, 7.0, -110.0};
    FrameObservation obs = synthetic_frame(truth, 0.0, 0.0, 100 + seed, 6);
    Rng rng(seed);
    for (auto& p : obs.views[1].points) p.yaw_deg = wrap_deg(p.yaw_deg + rng.uniform(-40, 40));
    RegistrationParams p;
    p.refinement.sigma_yaw_deg = 1e6;  // refine on positions only
    p.pose.estimator = PoseEstimator::kConsensus;
    const auto a = consensus_pose(obs.views[0].points, obs.views[1].points, obs.sim(0, 1), p.pose,
                                  p.refinement, p.ray_noise);
    p.pose.estimator = PoseEstimator::kRigidConsensus;
    const auto b = consensus_pose(obs.views[0].points, obs.views[1].points, obs.sim(0, 1), p.pose,
                                  p.refinement, p.ray_noise);
    ASSERT_TRUE(a && b);
    err_cons += std::hypot(a->x - truth.x, a->y - truth.y);
    err_rigid += std::hypot(b->x - truth.x, b->y - truth.y);
    EXPECT_NEAR(b->x, truth.x, 1e-6) << "seed " << seed;
    EXPECT_NEAR(b->y, truth.y, 1e-6) << "seed " << seed;
    EXPECT_NEAR(angle_diff_deg(b->yaw_deg, truth.yaw_deg), 0.0, 1e-6) << "seed " << seed;
  }
  EXPECT_GT(err_cons, 0.1);
  EXPECT_LT(err_rigid, 1e-4);
}

TEST(Registration, ComposeAndInverse) {
  const RelativePose a{3.0, -1.0, 70.0}, b{-2.0, 4.0, -150.0};
  const BevPoint p{1.5, 2.5, 10.0};
  const BevPoint ab_p = transform_point(compose(a, b), p);
  const BevPoint a_b_p = transform_point(a, transform_point(b, p));
  EXPECT_NEAR(ab_p.x, a_b_p.x, 1e-9);
  EXPECT_NEAR(ab_p.y, a_b_p.y, 1e-9);
  EXPECT_NEAR(angle_diff_deg(ab_p.yaw_deg, a_b_p.yaw_deg), 0.0, 1e-9);
  const RelativePose id = compose(a, inverse(a));
  EXPECT_NEAR(id.x, 0.0, 1e-9);
  EXPECT_NEAR(id.y, 0.0, 1e-9);
  EXPECT_NEAR(angle_diff_deg(id.yaw_deg, 0.0), 0.0, 1e-9);
}

// Three views: view 3 shares nobody with the reference but everybody with view 2, so
// only the pose tree (1 -> 2 -> 3) can register it.
TEST(Registration, PoseTreeChainsViewsThatMissTheReference) {
  const RelativePose two_in_one{8.0, 1.0, 120.0}, three_in_two{-3.0, 6.0, -70.0};
  Rng rng(5);
  FrameObservation obs;
  obs.views = {{1, {}}, {2, {}}, {3, {}}};
  auto add = [&](int a, int b, const RelativePose& b_in_a, int n) {
    const RelativePose a_in_b = inverse(b_in_a);
    for (int i = 0; i < n; ++i) {
      const BevPoint pa{rng.uniform(2, 14), rng.uniform(-6, 6), rng.uniform(-180, 180)};
      obs.views[a].points.push_back(pa);
      obs.views[b].points.push_back(transform_point(a_in_b, pa));
    }
  };
  add(0, 1, two_in_one, 6);    // views 1-2 share people 0-5
  add(1, 2, three_in_two, 6);  // views 2-3 share view 2's people 6-11
  const int n0 = 6, n1 = 12, n2 = 6;
  obs.similarity[{0, 1}] = MatX::Constant(n0, n1, 0.5);
  obs.similarity[{0, 2}] = MatX::Constant(n0, n2, 0.5);
  obs.similarity[{1, 2}] = MatX::Constant(n1, n2, 0.5);
  RegistrationParams p;
  p.pose.estimator = PoseEstimator::kRigidConsensus;
  p.matching.min_similarity = 0.0;
  const FrameRegistration star = register_frame(obs, p);
  p.pose.pose_tree = true;
  const FrameRegistration tree = register_frame(obs, p);
  const RelativePose truth3 = compose(two_in_one, three_in_two);
  ASSERT_EQ(tree.cameras.count(3), 1u);
  EXPECT_NEAR(tree.cameras.at(2).x, two_in_one.x, 1e-6);
  EXPECT_NEAR(tree.cameras.at(3).x, truth3.x, 1e-6);
  EXPECT_NEAR(tree.cameras.at(3).y, truth3.y, 1e-6);
  EXPECT_NEAR(angle_diff_deg(tree.cameras.at(3).yaw_deg, truth3.yaw_deg), 0.0, 1e-6);
  // The star registers view 3 against the reference from nobody in common: wrong.
  ASSERT_EQ(star.cameras.count(3), 1u);
  EXPECT_GT(std::hypot(star.cameras.at(3).x - truth3.x, star.cameras.at(3).y - truth3.y), 1.0);
}

// Two people 0.6 m apart, each seen 0.45 m off in the second view towards the other: by
// distance alone the greedy matching swaps them; weighting the (correct) appearance
// similarity in the order un-swaps them. A third, very similar person far away fixes
// the camera (SAM top-1: the identity pose).
TEST(Registration, MatchingOrderCanWeighTheSimilarity) {
  FrameObservation obs;
  obs.views = {{1, {{5.0, 0.0, 0.0}, {5.0, 0.6, 0.0}, {10.0, 5.0, 30.0}}},
               {2, {{5.0, 0.45, 0.0}, {5.0, 0.15, 0.0}, {10.0, 5.0, 30.0}}}};
  MatX sim(3, 3);
  sim << 0.9, 0.1, 0.1,  //
      0.1, 0.9, 0.1,     //
      0.1, 0.1, 0.99;
  obs.similarity[{0, 1}] = sim;
  RegistrationParams p;
  p.matching.min_similarity = 0.0;
  p.pose.top_k = 1;
  auto matched_pairs = [&](double weight) {
    p.matching.similarity_weight_m = weight;
    const FrameRegistration r = register_frame(obs, p);
    EXPECT_NEAR(r.cameras.at(2).x, 0.0, 1e-12);
    EXPECT_NEAR(r.cameras.at(2).yaw_deg, 0.0, 1e-12);
    std::set<std::pair<int, int>> out;
    for (const auto& s : r.subjects)
      if (s.members.size() == 2) out.insert({s.members[0].index, s.members[1].index});
    return out;
  };
  using Pairs = std::set<std::pair<int, int>>;
  EXPECT_EQ(matched_pairs(0.0), (Pairs{{0, 1}, {1, 0}, {2, 2}}));
  EXPECT_EQ(matched_pairs(1.0), (Pairs{{0, 0}, {1, 1}, {2, 2}}));
}

// The multi-view gate replaces min_similarity only when there are more than two views.
TEST(Registration, MultiviewGateAppliesOnlyBeyondTwoViews) {
  const FrameObservation two = synthetic_frame({6.0, 4.0, -150.0}, 0.0, 0.0, 3);
  RegistrationParams p;
  p.matching.min_similarity = 0.5;
  auto matched = [](const FrameRegistration& r) {
    int n = 0;
    for (const auto& s : r.subjects) n += s.members.size() > 1;
    return n;
  };
  const int base_two = matched(register_frame(two, p));
  EXPECT_EQ(base_two, 8);
  // Three views: the second view's observation repeated as a third (identical points).
  FrameObservation three = two;
  three.views.push_back({3, two.views[1].points});
  three.similarity[{0, 2}] = two.sim(0, 1);
  three.similarity[{1, 2}] = MatX::Constant(8, 8, 0.2);
  three.similarity[{1, 2}].diagonal().setConstant(0.8);
  const int base_three = matched(register_frame(three, p));
  EXPECT_EQ(base_three, 8);
  p.matching.multiview_min_similarity = 0.99;  // above every similarity
  EXPECT_EQ(matched(register_frame(two, p)), base_two);
  EXPECT_EQ(matched(register_frame(three, p)), 0);
}

TEST(Registration, SplitClusterLeavesOneMemberPerView) {
  FrameObservation obs;
  obs.views = {{1, {{0, 0, 0}, {0, 0, 0}}}, {2, {{0, 0, 0}, {0, 0, 0}}}, {3, {{0, 0, 0}}}};
  MatX s01(2, 2), s02(2, 1), s12(2, 1);
  s01 << 0.9, 0.1, 0.2, 0.8;
  s02 << 0.3, 0.7;
  s12 << 0.2, 0.9;
  obs.similarity[{0, 1}] = s01;
  obs.similarity[{0, 2}] = s02;
  obs.similarity[{1, 2}] = s12;
  const auto parts = split_cluster({{0, 0}, {0, 1}, {1, 0}, {1, 1}, {2, 0}}, obs, 0.5);
  ASSERT_EQ(parts.size(), 2u);
  // Pivot (0,0) takes (1,0) (0.9) but not (2,0) (0.3 < 0.5); the rest forms one cluster.
  EXPECT_EQ(parts[0], (std::vector<std::pair<int, int>>{{0, 0}, {1, 0}}));
  EXPECT_EQ(parts[1], (std::vector<std::pair<int, int>>{{0, 1}, {1, 1}, {2, 0}}));
}

TEST(Registration, MultiViewConstraintsKeepOnePerViewAndNoConstraintsDoesNot) {
  // Two people standing 1 m apart in view 1 and seen by views 2 and 3.
  FrameObservation obs;
  obs.frame = 1;
  obs.views = {{1, {{5, 0, 0}, {5, 1, 0}}}, {2, {{5, 0.5, 0}}}, {3, {{5, 0.4, 0}}}};
  MatX s01(2, 1), s02(2, 1), s12(1, 1);
  s01 << 0.9, 0.6;
  s02 << 0.6, 0.9;
  s12 << 0.8;
  obs.similarity[{0, 1}] = s01;
  obs.similarity[{0, 2}] = s02;
  obs.similarity[{1, 2}] = s12;
  RegistrationParams p;
  p.matching.min_similarity = 0.5;
  p.pose.top_k = 1;
  p.pose.estimator = PoseEstimator::kSam;
  // Identity poses: yaw 0 everywhere, the SAM pair puts view 2 near the origin offset.
  auto count_max = [](const FrameRegistration& r) {
    size_t m = 0;
    for (const auto& s : r.subjects) m = std::max(m, s.members.size());
    return m;
  };
  p.matching.method = MultiViewMatching::kNoConstraints;
  const auto loose = register_frame(obs, p);
  p.matching.method = MultiViewMatching::kConstrained;
  const auto strict = register_frame(obs, p);
  EXPECT_GT(count_max(loose), count_max(strict));
  for (const auto& s : strict.subjects) {
    std::set<int> views;
    for (const auto& d : s.members) EXPECT_TRUE(views.insert(d.view).second);
  }
}

// Three views (1, 2, 3) each seeing an anchor person identically and one more detection;
// with anchored_params (SAM on the top-1 pair) the anchor fixes identity poses.
FrameObservation anchored_views(const std::vector<BevPoint>& second) {
  FrameObservation obs;
  obs.frame = 1;
  const BevPoint anchor{0, 5, 0};
  for (int v = 0; v < 3; ++v) obs.views.push_back({v + 1, {anchor, second[v]}});
  MatX s(2, 2);
  s << 0.99, 0.1, 0.1, 0.9;
  obs.similarity[{0, 1}] = s;
  obs.similarity[{0, 2}] = s;
  obs.similarity[{1, 2}] = s;
  return obs;
}

RegistrationParams anchored_params() {
  RegistrationParams p;
  p.matching.min_similarity = 0.5;
  p.pose.top_k = 1;
  p.pose.estimator = PoseEstimator::kSam;
  return p;
}

// A chain X - Y - Z of detections in three views, each link 1.5 m or less but X and Z
// 2.9 m apart: union-find joins all three into one subject (one member per view, so the
// split keeps it); the greedy merge stops where a member pair would leave the gate.
TEST(Registration, GreedyMergeKeepsEveryMemberPairInsideTheGate) {
  FrameObservation obs = anchored_views({{5.0, 0, 0}, {6.5, 0, 0}, {7.9, 0, 0}});
  RegistrationParams p = anchored_params();
  auto sizes = [](const FrameRegistration& r) {
    std::multiset<size_t> n;
    for (const auto& sub : r.subjects) n.insert(sub.members.size());
    return n;
  };
  p.matching.method = MultiViewMatching::kConstrained;
  const FrameRegistration chained = register_frame(obs, p);
  ASSERT_EQ(chained.cameras.size(), 2u);
  EXPECT_NEAR(chained.cameras.at(2).x, 0.0, 1e-9);
  EXPECT_EQ(sizes(chained), (std::multiset<size_t>{3, 3}));
  p.matching.method = MultiViewMatching::kGreedyMerge;
  const FrameRegistration greedy = register_frame(obs, p);
  EXPECT_EQ(sizes(greedy), (std::multiset<size_t>{1, 2, 3}));
  for (const auto& sub : greedy.subjects) {
    if (sub.members.size() != 2) continue;
    // Y - Z (1.4 m) is the closer link, so it is the one kept.
    EXPECT_EQ(sub.members[0], (DetectionRef{2, 1}));
    EXPECT_EQ(sub.members[1], (DetectionRef{3, 1}));
  }
  p.matching.merge_max_spread_m = 3.0;  // a wider spread lets X join
  EXPECT_EQ(sizes(register_frame(obs, p)), (std::multiset<size_t>{3, 3}));
  p.matching.merge_max_spread_m = 0.0;
  // With two views it is the two-view greedy one-to-one matching.
  FrameObservation two = obs;
  two.views.pop_back();
  two.similarity.erase({0, 2});
  two.similarity.erase({1, 2});
  const FrameRegistration a = register_frame(two, p);
  p.matching.method = MultiViewMatching::kConstrained;
  const FrameRegistration b = register_frame(two, p);
  ASSERT_EQ(a.subjects.size(), b.subjects.size());
  for (size_t k = 0; k < a.subjects.size(); ++k)
    EXPECT_EQ(a.subjects[k].members, b.subjects[k].members);
}

// `views` views (view 1 the reference) of `people` people, each view seeing a random
// half of them; similarity 0.9 for the same person, 0.2 otherwise.
FrameObservation multi_view_frame(int views, int people, double noise_m, double noise_deg,
                                  uint64_t seed, std::vector<RelativePose>* truth) {
  Rng rng(seed);
  std::vector<BevPoint> world;  // the reference ego frame
  for (int i = 0; i < people; ++i)
    world.push_back({rng.uniform(2, 12), rng.uniform(-5, 5), rng.uniform(-180, 180)});
  FrameObservation obs;
  std::vector<std::vector<int>> seen(views);
  truth->assign(views, RelativePose{});
  for (int v = 0; v < views; ++v) {
    if (v > 0) (*truth)[v] = {rng.uniform(-4, 14), rng.uniform(-8, 8), rng.uniform(-180, 180)};
    const RelativePose to_view = inverse((*truth)[v]);
    ViewObservation vo{v + 1, {}};
    for (int i = 0; i < people; ++i) {
      if (rng.uniform() > 0.5) continue;
      const BevPoint p = transform_point(to_view, world[i]);
      vo.points.push_back({p.x + rng.normal(0, noise_m), p.y + rng.normal(0, noise_m),
                           wrap_deg(p.yaw_deg + rng.normal(0, noise_deg))});
      seen[v].push_back(i);
    }
    obs.views.push_back(vo);
  }
  for (int a = 0; a < views; ++a)
    for (int b = a + 1; b < views; ++b) {
      MatX sim(seen[a].size(), seen[b].size());
      for (size_t i = 0; i < seen[a].size(); ++i)
        for (size_t j = 0; j < seen[b].size(); ++j)
          sim(i, j) = seen[a][i] == seen[b][j] ? 0.9 : 0.2;
      obs.similarity[{a, b}] = sim;
    }
  return obs;
}

TEST(Registration, JointRefinementImprovesNoisyMultiViewPoses) {
  RegistrationParams p;
  p.pose.estimator = PoseEstimator::kRigidConsensus;
  p.pose.pose_tree = true;
  p.pose.consensus_radius_m = 2.5;
  p.matching.method = MultiViewMatching::kGreedyMerge;
  p.matching.min_similarity = 0.5;
  auto camera_error = [&](const FrameObservation& obs, const std::vector<RelativePose>& truth,
                          int rounds) {
    p.refinement.joint_rounds = rounds;
    const FrameRegistration r = register_frame(obs, p);
    double e = 0;
    for (size_t v = 1; v < truth.size(); ++v) {
      const RelativePose& c = r.cameras.at(static_cast<int>(v) + 1);
      e += std::hypot(c.x - truth[v].x, c.y - truth[v].y);
    }
    return e;
  };
  std::vector<RelativePose> truth;
  // Exact observations: the refinement keeps the exact poses.
  const FrameObservation exact = multi_view_frame(4, 12, 0.0, 0.0, 5, &truth);
  EXPECT_NEAR(camera_error(exact, truth, 3), 0.0, 1e-6);
  double before = 0, after = 0;
  for (uint64_t seed = 0; seed < 15; ++seed) {
    const FrameObservation obs = multi_view_frame(5, 14, 0.4, 12.0, 100 + seed, &truth);
    before += camera_error(obs, truth, 0);
    after += camera_error(obs, truth, 3);
  }
  EXPECT_LT(after, 0.7 * before) << before << " -> " << after;
  // Two views: no joint refinement (the consensus already refined the one pose).
  const FrameObservation two = multi_view_frame(2, 10, 0.4, 12.0, 7, &truth);
  EXPECT_EQ(camera_error(two, truth, 0), camera_error(two, truth, 3));
}

// The oracle-cameras estimator takes the given poses as they are (no refinement, even
// with joint rounds) and matches the subjects in their frame; a wrong given pose leaves
// the people unmatched, so the matching really uses it.
TEST(Registration, TruthEstimatorUsesTheGivenCameras) {
  std::vector<RelativePose> truth;
  FrameObservation obs = multi_view_frame(3, 12, 0.3, 10.0, 11, &truth);
  for (int v = 1; v < 3; ++v) obs.true_cameras[v + 1] = truth[v];
  RegistrationParams p;
  p.pose.estimator = PoseEstimator::kTruth;
  p.pose.pose_tree = true;
  p.refinement.joint_rounds = 3;
  p.matching.method = MultiViewMatching::kGreedyMerge;
  p.matching.min_similarity = 0.5;
  auto matched_members = [](const FrameRegistration& r) {
    int n = 0;
    for (const auto& s : r.subjects)
      n += s.members.size() > 1 ? static_cast<int>(s.members.size()) : 0;
    return n;
  };
  const FrameRegistration r = register_frame(obs, p);
  for (int v = 1; v < 3; ++v) {
    const RelativePose& c = r.cameras.at(v + 1);
    EXPECT_EQ(c.x, truth[v].x);
    EXPECT_EQ(c.y, truth[v].y);
    EXPECT_EQ(c.yaw_deg, truth[v].yaw_deg);
  }
  const int with_truth = matched_members(r);
  EXPECT_GE(with_truth, 8);
  // Shift view 3's given pose by 20 m: its detections no longer meet the others'.
  obs.true_cameras[3].x += 20.0;
  const FrameRegistration wrong = register_frame(obs, p);
  EXPECT_EQ(wrong.cameras.at(3).x, truth[2].x + 20.0);
  EXPECT_LT(matched_members(wrong), with_truth);
}

// Three views of one person (plus an anchor fixing identity poses): the paper's fusion
// takes the member nearest the centroid, kMean the mean position and circular mean yaw.
TEST(Registration, MeanFusionAveragesEveryMember) {
  FrameObservation obs = anchored_views({{5.0, 0.0, 10}, {5.3, 0.0, 20}, {5.0, 0.6, -30}});
  RegistrationParams p = anchored_params();
  p.matching.method = MultiViewMatching::kGreedyMerge;
  auto person = [](const FrameRegistration& r) {
    for (const auto& sub : r.subjects)
      if (sub.members.size() == 3 && sub.members[0].index == 1) return sub.point;
    return BevPoint{-1, -1, -1};
  };
  const BevPoint member = person(register_frame(obs, p));
  EXPECT_NEAR(member.x, 5.0, 1e-9);  // (5, 0) is nearest the centroid (5.1, 0.2)
  EXPECT_NEAR(member.y, 0.0, 1e-9);
  EXPECT_NEAR(member.yaw_deg, 10.0, 1e-9);
  p.fusion.method = SubjectFusion::kMean;
  const BevPoint mean = person(register_frame(obs, p));
  EXPECT_NEAR(mean.x, 5.1, 1e-9);
  EXPECT_NEAR(mean.y, 0.2, 1e-9);
  const double expected_yaw = rad_to_deg(
      std::atan2(std::sin(deg_to_rad(10)) + std::sin(deg_to_rad(20)) + std::sin(deg_to_rad(-30)),
                 std::cos(deg_to_rad(10)) + std::cos(deg_to_rad(20)) + std::cos(deg_to_rad(-30))));
  EXPECT_NEAR(mean.yaw_deg, expected_yaw, 1e-9);
  EXPECT_GT(std::abs(expected_yaw - 10.0), 5.0);
}

// Two views that share one person, with face yaws 25 degrees off: a single pair cannot fix
// the rotation, but each camera's wearer is seen by the other camera, and the two camera
// centres give it from positions.
TEST(Registration, WearerHypothesesRegisterViewsThatShareOnePerson) {
  double err_without = 0, err_with = 0;
  for (uint64_t seed = 0; seed < 12; ++seed) {
    Rng rng(300 + seed);
    const RelativePose truth{rng.uniform(5, 9), rng.uniform(-2, 2), rng.uniform(120, 170)};
    const RelativePose to_unr = inverse(truth);
    auto noisy = [&](BevPoint p) {
      return BevPoint{p.x + rng.normal(0, 0.1), p.y + rng.normal(0, 0.1),
                      wrap_deg(p.yaw_deg + rng.normal(0, 25))};
    };
    const BevPoint person{rng.uniform(3, 5), rng.uniform(-1, 1), rng.uniform(-180, 180)};
    std::vector<BevPoint> ref = {noisy(person), noisy({truth.x, truth.y, truth.yaw_deg})};
    std::vector<BevPoint> unr = {noisy(transform_point(to_unr, person)),
                                 noisy({to_unr.x, to_unr.y, to_unr.yaw_deg})};
    for (int k = 0; k < 2; ++k) {  // people only one view sees
      ref.push_back({rng.uniform(2, 12), rng.uniform(-5, 5), rng.uniform(-180, 180)});
      unr.push_back({rng.uniform(2, 12), rng.uniform(-5, 5), rng.uniform(-180, 180)});
    }
    MatX sim = MatX::Constant(4, 4, 0.2);
    sim(0, 0) = 0.9;
    RegistrationParams p;
    p.pose.estimator = PoseEstimator::kRigidConsensus;
    p.pose.consensus_radius_m = 2.5;
    auto err = [&](const std::optional<RelativePose>& t) {
      return t ? std::hypot(t->x - truth.x, t->y - truth.y) : 100.0;
    };
    err_without += err(consensus_pose(ref, unr, sim, p.pose, p.refinement, p.ray_noise));
    p.pose.wearer_hypotheses = true;
    err_with += err(consensus_pose(ref, unr, sim, p.pose, p.refinement, p.ray_noise));
  }
  EXPECT_LT(err_with, 0.4 * err_without) << err_without << " -> " << err_with;
  EXPECT_LT(err_with / 12, 0.5);
}

TEST(Registration, RayNoiseCovarianceIsLongAlongTheRay) {
  RayNoiseModel m;
  m.floor_m = 0.1, m.along_per_m = 0.06, m.cross_per_m = 0.01;
  const BevPoint p{6.0, 8.0, 0.0};  // 10 m away, ray (0.6, 0.8)
  const Eigen::Matrix2d c = ray_noise_covariance(p, m);
  const Eigen::Vector2d u(0.6, 0.8), v(-0.8, 0.6);
  EXPECT_NEAR(u.dot(c * u), 0.01 + 0.36, 1e-12);
  EXPECT_NEAR(v.dot(c * v), 0.01 + 0.01, 1e-12);
  EXPECT_NEAR(u.dot(c * v), 0.0, 1e-12);
  EXPECT_TRUE(ray_noise_covariance({0, 0, 0}, m).isApprox(0.01 * Eigen::Matrix2d::Identity()));
}

// Distance noise proportional to the distance (6 % of it, as LocoNet's), exact bearings,
// people from 2 to 18 m: weighting each residual by its ray covariance (the likelihood of
// that noise) trusts the near people's positions more than the far ones', the isotropic
// refinement weighs them alike.
TEST(Registration, RayNoiseRefinementTrustsNearPeopleMore) {
  double err_iso = 0, err_ray = 0;
  const int frames = 40;
  for (int f = 0; f < frames; ++f) {
    Rng rng(500 + f);
    const RelativePose truth{rng.uniform(8, 12), rng.uniform(-3, 3), rng.uniform(100, 160)};
    const RelativePose to_unr = inverse(truth);
    std::vector<BevPoint> ref, unr;
    auto along_ray = [&](BevPoint p) {
      const double f = 1 + rng.normal(0, 0.06);
      return BevPoint{p.x * f, p.y * f, wrap_deg(p.yaw_deg + rng.normal(0, 10))};
    };
    for (int k = 0; k < 8; ++k) {
      const BevPoint person{rng.uniform(2, 14), rng.uniform(-4, 4), rng.uniform(-180, 180)};
      ref.push_back(along_ray(person));
      unr.push_back(along_ray(transform_point(to_unr, person)));
    }
    MatX sim = MatX::Constant(8, 8, 0.1);
    sim.diagonal().setConstant(0.9);
    RegistrationParams p;
    p.pose.estimator = PoseEstimator::kRigidConsensus;
    p.pose.consensus_radius_m = 2.5;
    auto err = [&](const std::optional<RelativePose>& t) {
      return t ? std::hypot(t->x - truth.x, t->y - truth.y) : 100.0;
    };
    err_iso += err(consensus_pose(ref, unr, sim, p.pose, p.refinement, p.ray_noise));
    p.ray_noise.enabled = true;
    p.ray_noise.floor_m = 0.05;
    p.ray_noise.cross_per_m = 0.0;
    err_ray += err(consensus_pose(ref, unr, sim, p.pose, p.refinement, p.ray_noise));
  }
  EXPECT_LT(err_ray, 0.8 * err_iso) << err_iso / frames << " -> " << err_ray / frames;
}

// Two views whose relative pose `cam` is fixed by 12 exactly seen anchors, after the given
// extra detections (each in its own view's frame). Every extra pair has similarity 0.6:
// matched by the 0.5 gate, but no inlier of the pose consensus (0.7), so the extras cannot
// move the pose.
FrameObservation ray_anchored_frame(const RelativePose& cam, std::vector<BevPoint> ref_extra,
                                    std::vector<BevPoint> unr_extra) {
  const RelativePose to_unr = inverse(cam);
  const int nr = static_cast<int>(ref_extra.size()), nu = static_cast<int>(unr_extra.size());
  FrameObservation obs;
  obs.views = {{1, std::move(ref_extra)}, {2, std::move(unr_extra)}};
  for (int k = 0; k < 12; ++k) {
    const BevPoint a{3.0 + 0.5 * k, k % 2 ? 3.0 : -3.0, 30.0 * k};
    obs.views[0].points.push_back(a);
    obs.views[1].points.push_back(transform_point(to_unr, a));
  }
  MatX sim = MatX::Constant(nr + 12, nu + 12, 0.0);
  sim.topLeftCorner(nr, nu).setConstant(0.6);
  for (int k = 0; k < 12; ++k) sim(nr + k, nu + k) = 1.0;
  obs.similarity[{0, 1}] = sim;
  return obs;
}

RegistrationParams ray_anchored_params() {
  RegistrationParams p;
  p.pose.estimator = PoseEstimator::kRigidConsensus;
  p.pose.consensus_radius_m = 2.5;
  p.matching.min_similarity = 0.5;
  p.pose.consensus_min_similarity = 0.7;
  p.ray_noise.enabled = true;
  return p;
}

// Two views at right angles see one person; each distance is 1 m off. The plain mean is
// off in both axes, the information-weighted mean lands near the rays' intersection.
TEST(Registration, RayNoiseFusionIntersectsTheRays) {
  const BevPoint person{6.0, 0.0, 0.0};
  const RelativePose cam{6.0, -6.0, 90.0};  // view 2 at (6, -6) looking along +y
  const RelativePose to_unr = inverse(cam);
  const BevPoint seen = transform_point(to_unr, person);  // 6 m straight ahead
  const FrameObservation obs =
      ray_anchored_frame(cam, {{7.0, 0.0, 0.0}}, {{seen.x + 1.0, seen.y, seen.yaw_deg}});
  RegistrationParams p = ray_anchored_params();
  p.ray_noise.floor_m = 0.01;
  p.ray_noise.cross_per_m = 0.0;
  const FrameRegistration r = register_frame(obs, p);
  const RegisteredSubject* fused = nullptr;
  for (const auto& sub : r.subjects)
    if (sub.members.size() == 2 && sub.members[0].index == 0) fused = &sub;
  ASSERT_NE(fused, nullptr);
  // Ray of view 1: the x axis through (7, 0); ray of view 2: x = 6. They cross at (6, 0).
  EXPECT_NEAR(r.cameras.at(2).x, cam.x, 1e-6);
  EXPECT_NEAR(fused->point.x, 6.0, 0.02);
  EXPECT_NEAR(fused->point.y, 0.0, 0.02);
  p.ray_noise.enabled = false;
  const FrameRegistration plain = register_frame(obs, p);
  for (const auto& sub : plain.subjects)
    if (sub.members.size() == 2 && sub.members[0].index == 0) {
      EXPECT_NEAR(sub.point.x, 6.5, 1e-6);  // the mean of (7, 0) and (6, 1)
      EXPECT_NEAR(sub.point.y, 0.5, 1e-6);
    }
}

// A far person whose two views disagree along the reference ray by 1.6 m, and a look-alike
// 1.2 m across that ray: by Euclidean distance the look-alike is nearer, by the Mahalanobis
// distance under the ray noise the true partner is.
TEST(Registration, RayNoiseMatchingPrefersAlongTheRayDisagreement) {
  const RelativePose cam{6.0, -6.0, 90.0};
  const RelativePose to_unr = inverse(cam);
  const FrameObservation obs = ray_anchored_frame(
      cam, {{15.6, 0.0, 0.0}},
      {transform_point(to_unr, {14.0, 0.0, 0.0}), transform_point(to_unr, {15.6, 1.2, 0.0})});
  RegistrationParams p = ray_anchored_params();
  p.ray_noise.floor_m = 0.3;
  p.ray_noise.along_per_m = 0.06;
  p.ray_noise.cross_per_m = 0.0;
  auto partner = [&]() {
    for (const auto& sub : register_frame(obs, p).subjects)
      if (sub.members.size() == 2 && sub.members[0].view == 1 && sub.members[0].index == 0)
        return sub.members[1].index;
    return -1;
  };
  EXPECT_EQ(partner(), 1);  // Euclidean: the look-alike
  p.ray_noise.match_scale_m = 0.7;
  EXPECT_EQ(partner(), 0);
}

TEST(Appearance, SimilarColoursScoreHigherThanDifferentOnes) {
  BgrImage img;
  img.width = 60;
  img.height = 100;
  img.bgr.assign(60 * 100 * 3, 0);
  auto fill = [&](int x1, int x2, unsigned char b, unsigned char g, unsigned char r) {
    for (int y = 0; y < 100; ++y)
      for (int x = x1; x < x2; ++x) {
        unsigned char* p = &img.bgr[(y * 60 + x) * 3];
        p[0] = b, p[1] = g, p[2] = r;
      }
  };
  fill(0, 20, 200, 30, 30);   // blue person
  fill(20, 40, 190, 40, 35);  // another blue person
  fill(40, 60, 20, 30, 210);  // red person
  Detection a, b, c;
  a.bbox = {0, 0, 20, 100, 1};
  b.bbox = {20, 0, 40, 100, 1};
  c.bbox = {40, 0, 60, 100, 1};
  const auto f = appearance_features(img, {a, b, c});
  const double ab = appearance_similarity(f[0], f[1]), ac = appearance_similarity(f[0], f[2]);
  EXPECT_GT(ab, 0.9);
  EXPECT_LT(ac, 0.2);
  EXPECT_GE(ac, 0.0);
  EXPECT_LE(ab, 1.0 + 1e-12);
}

}  // namespace
}  // namespace csrd
