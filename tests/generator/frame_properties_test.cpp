// Properties every generated frame must have, checked on real generated frames.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <map>
#include <set>

#include "core/error.h"
#include "generator/annotate.h"
#include "generator/frame_builder.h"

namespace csrd {
namespace {

SceneConfig small_config(const std::string& preset) {
  ConfigRequest r;
  r.preset = preset;
  r.frames = 24;
  return resolve_config(r);
}

// Independent of Embree: the nearest hit by Moller-Trumbore in double precision over
// every triangle. mesh = index into `meshes`, -1 for none.
struct BruteHit {
  int mesh = -1;
  size_t prim = 0;
  double t = 0;
};
BruteHit brute_force_nearest(const std::vector<const TriangleMesh*>& meshes, const Vec3& origin,
                             const Vec3& dir, double t_near, double t_far) {
  BruteHit best;
  best.t = t_far;
  for (size_t k = 0; k < meshes.size(); ++k) {
    const TriangleMesh* m = meshes[k];
    for (size_t t = 0; t < m->num_triangles(); ++t) {
      const Vec3 a = m->positions[m->indices[3 * t]].cast<double>();
      const Vec3 b = m->positions[m->indices[3 * t + 1]].cast<double>();
      const Vec3 c = m->positions[m->indices[3 * t + 2]].cast<double>();
      const Vec3 e1 = b - a, e2 = c - a, p = dir.cross(e2);
      const double det = e1.dot(p);
      if (std::abs(det) < 1e-14) continue;
      const Vec3 s = origin - a;
      const double u = s.dot(p) / det;
      if (u < 0 || u > 1) continue;
      const Vec3 q = s.cross(e1);
      const double v = dir.dot(q) / det;
      if (v < 0 || u + v > 1) continue;
      const double dist = e2.dot(q) / det;
      if (dist > t_near && dist < best.t) best = {static_cast<int>(k), t, dist};
    }
  }
  return best;
}

class FrameProperties : public ::testing::TestWithParam<std::string> {};

TEST_P(FrameProperties, HoldOnGeneratedFrames) {
  const SceneConfig config = small_config(GetParam());
  const FrameBuilder builder(config);
  int keypoints_checked = 0, visibility_disagreements = 0, visibility_checked = 0;
  // The brute-force reference costs rays x triangles: a few frames suffice.
  const int frames = GetParam() == "csrd5" ? 4 : 8;
  for (int frame = 0; frame < frames; ++frame) {
    const BuiltFrame built = builder.build(frame);
    // Round-trip through the file format: the checks below use what a user reads.
    const FrameAnnotation f = frame_annotation_from_json(
        parse_json_text(dump_json(to_json(built.annotation)), "frame"), "frame");
    const int walkers = static_cast<int>(f.subjects.size()) - config.camera_wearers;
    EXPECT_GE(walkers, config.walkers_min);
    EXPECT_LE(walkers, config.walkers_max);
    EXPECT_EQ(static_cast<int>(f.cameras.size()), config.views);
    // The crowd: everyone but the rendered cameras within crowd_radius_m of one focus, so
    // no two of them are further apart than the disc's diameter.
    if (config.crowd_radius_m > 0) {
      std::vector<Vec2> crowd;
      for (const auto& s : f.subjects) {
        bool rendered = false;
        for (const auto& cam : f.cameras) rendered |= cam.wearer_id == s.id;
        if (!rendered) crowd.push_back(s.position);
      }
      for (size_t i = 0; i < crowd.size(); ++i)
        for (size_t j = i + 1; j < crowd.size(); ++j)
          EXPECT_LE((crowd[i] - crowd[j]).norm(), 2 * config.crowd_radius_m + 1e-9)
              << "frame " << frame;
    }
    for (size_t i = 0; i < f.subjects.size(); ++i) {
      const auto& s = f.subjects[i];
      EXPECT_LE(std::abs(s.position.x()), config.area_x_m / 2) << "frame " << frame;
      EXPECT_LE(std::abs(s.position.y()), config.area_y_m / 2) << "frame " << frame;
      EXPECT_GE(s.height_m, config.height_min_m - 1e-9);
      EXPECT_LE(s.height_m, config.height_max_m + 1e-9);
      EXPECT_GT(
          built.city->layout.obstacle_gap(s.position, built.people[i].posed.footprint_radius_m),
          config.prop_clearance_m - 1e-6);
      for (size_t j = i + 1; j < f.subjects.size(); ++j)
        EXPECT_GE((s.position - f.subjects[j].position).norm(), config.min_distance_m - 1e-6);
      // Yaw convention: the face points along (cos yaw, sin yaw): the nose is ahead of
      // the midpoint of the ears.
      const Vec3 ears = 0.5 * (s.joints_world[kLeftEar] + s.joints_world[kRightEar]);
      const Vec2 face = (s.joints_world[kNose] - ears).head<2>().normalized();
      EXPECT_GT(face.dot(heading_vector(s.yaw_deg)), 0.7)
          << "frame " << frame << " subject " << s.id;
      // COCO left is the person's left: left shoulder lies at positive ego y.
      const Vec2 left =
          point_in_ego(Pose2{s.position, s.yaw_deg}, s.joints_world[kLeftShoulder].head<2>());
      EXPECT_GT(left.y(), 0.05);
    }
    for (const auto& cam : f.cameras) {
      const SubjectAnnotation* wearer = f.find_subject(cam.wearer_id);
      ASSERT_NE(wearer, nullptr);
      EXPECT_TRUE(wearer->is_camera_wearer);
      // The camera sits at the wearer's eyes.
      const Vec3 eyes = 0.5 * (wearer->joints_world[kLeftEye] + wearer->joints_world[kRightEye]);
      EXPECT_LT((cam.position - eyes).norm(), 0.08) << "frame " << frame << " view " << cam.view;
      EXPECT_NEAR(cam.position.z(), eyes.z(), 0.05);
      // Yaw / pitch / roll agree with the pose, and the optical axis with yaw.
      const Rigid3 world_from_cam = cam.camera.cam_from_world.inverse();
      const auto ypr = yaw_pitch_roll_from_world_from_cam(world_from_cam.linear());
      EXPECT_NEAR(angle_diff_deg(ypr.yaw_deg, cam.yaw_deg), 0.0, 1e-5);
      EXPECT_NEAR(ypr.pitch_deg, cam.pitch_deg, 1e-5);
      EXPECT_NEAR(ypr.roll_deg, cam.roll_deg, 1e-5);
      EXPECT_GE(cam.pitch_deg, config.pitch_deg_min - 1e-6);
      EXPECT_LE(cam.pitch_deg, config.pitch_deg_max + 1e-6);
      EXPECT_LE(angle_diff_deg(cam.yaw_deg, wearer->yaw_deg), config.head_turn_deg_max + 1e-6);
      EXPECT_NEAR((world_from_cam.translation() - cam.position).norm(), 0.0, 1e-6);
    }
    std::vector<const TriangleMesh*> meshes;
    for (const auto& m : built.scene->city().meshes()) meshes.push_back(&m);
    const size_t city_meshes = meshes.size();
    for (const auto& p : built.scene->people()) meshes.push_back(&p.mesh);
    for (const auto& view : f.views) {
      const CameraAnnotation* cam = f.find_camera(view.view);
      ASSERT_NE(cam, nullptr);
      for (const auto& a : view.annotations) {
        const SubjectAnnotation* s = f.find_subject(a.id);
        ASSERT_NE(s, nullptr);
        EXPECT_NE(a.id, cam->wearer_id);
        const size_t person = static_cast<size_t>(s - f.subjects.data());
        for (int j = 0; j < kNumCocoJoints; ++j) {
          const Keypoint& kp = a.keypoints[j];
          const Vec3 uvz = cam->camera.project(s->joints_world[j]);
          if (uvz.z() > kCameraNearM) {
            EXPECT_NEAR(kp.u, uvz.x(), 0.01);
            EXPECT_NEAR(kp.v, uvz.y(), 0.01);
            ++keypoints_checked;
          }
          const bool inside = uvz.z() > kCameraNearM && cam->camera.in_image(uvz.x(), uvz.y());
          if (!inside) {
            EXPECT_EQ(kp.vis, kOutsideImage);
            continue;
          }
          // The annotator's rule (annotate.h) on the brute-force nearest hit.
          const Vec3 origin = cam->camera.position_in_world();
          const Vec3 d = s->joints_world[j] - origin;
          const BruteHit hit =
              brute_force_nearest(meshes, origin, d.normalized(), kCameraNearM, d.norm());
          const PosedHuman& posed = built.people[person].posed;
          const int own_mesh = static_cast<int>(city_meshes + person);
          const auto& cover = posed.joint_covering_joints[j];
          const bool blocked =
              hit.mesh >= 0 &&
              (hit.mesh != own_mesh ||
               !std::binary_search(cover.begin(), cover.end(), posed.triangle_joint[hit.prim]) ||
               d.norm() - hit.t > posed.joint_local_radius_m[j]);
          ++visibility_checked;
          if ((kp.vis == kOccluded) != blocked) {
            ++visibility_disagreements;
            if (visibility_disagreements < 10)
              std::printf("disagree: frame %d view %d id %d joint %d vis %d reference-blocked %d\n",
                          frame, view.view, a.id, j, kp.vis, blocked);
          }
        }
        // Boxes contain the projected in-image keypoints.
        for (const auto& kp : a.keypoints) {
          if (kp.vis == kOutsideImage) continue;
          EXPECT_GE(kp.u, a.bbox_full[0] - 1e-3);
          EXPECT_LE(kp.u, a.bbox_full[2] + 1e-3);
          EXPECT_GE(kp.v, a.bbox_full[1] - 1e-3);
          EXPECT_LE(kp.v, a.bbox_full[3] + 1e-3);
        }
      }
    }
  }
  EXPECT_GT(keypoints_checked, 200);
  EXPECT_GT(visibility_checked, 200);
  // Embree's candidates with csrd's decisions vs the brute force: the same double-precision
  // test, so they differ only where two surfaces tie within rounding.
  EXPECT_LE(visibility_disagreements, visibility_checked / 200)
      << visibility_disagreements << " of " << visibility_checked << " visibility flags disagree";
  std::printf("[info] %s: %d keypoints re-projected, %d visibility flags checked, %d disagree\n",
              GetParam().c_str(), keypoints_checked, visibility_checked, visibility_disagreements);
}

INSTANTIATE_TEST_SUITE_P(Presets, FrameProperties, ::testing::Values("csrd2", "csrd5"));

TEST(FrameBuilder, MostPeopleAreInFrontOfSomeCamera) {
  const FrameBuilder builder(small_config("csrd5"));
  int seen = 0, total = 0;
  for (int frame = 0; frame < 10; ++frame) {
    const BuiltFrame built = builder.build(frame);
    for (const auto& s : built.annotation.subjects) {
      ++total;
      bool in_some_view = false;
      for (const auto& v : built.annotation.views)
        for (const auto& a : v.annotations) in_some_view |= a.id == s.id;
      seen += in_some_view;
    }
  }
  EXPECT_GT(seen, 0.8 * total) << seen << " of " << total;
}

// Re-id benchmarks give train and test disjoint people; one person is never in two places.
TEST(FrameBuilder, SplitsDrawDisjointIdentityPoolsAndNoFrameShowsAPersonTwice) {
  auto identities_by_split = [](const SceneConfig& config) {
    const FrameBuilder builder(config);
    std::map<std::string, std::set<int>> by_split;
    for (int frame = 0; frame < config.total_frames(); ++frame) {
      const BuiltFrame built = builder.build(frame, ListingRule::kSampledSurface);
      std::set<int> in_frame;
      for (const auto& s : built.annotation.subjects) {
        EXPECT_TRUE(in_frame.insert(s.identity).second)
            << "frame " << frame << " shows identity " << s.identity << " twice";
        by_split[built.annotation.split].insert(s.identity);
      }
    }
    return by_split;
  };
  ConfigRequest r;
  r.preset = "csrd2";
  r.frames = 16;
  const SceneConfig pooled = resolve_config(r);
  auto split = identities_by_split(pooled);
  ASSERT_GT(split["train"].size(), 100u);
  ASSERT_GT(split["test"].size(), 100u);
  const int boundary = pooled.train_identities();
  EXPECT_LT(*split["train"].rbegin(), boundary);
  EXPECT_GE(*split["test"].begin(), boundary);
  // Look-alikes copy within their pool, so no test person wears a train person's clothes.
  const FrameBuilder builder(pooled);
  for (int id : split["test"]) {
    const int source = builder.appearance().appearance(id).lookalike_of;
    if (source >= 0) EXPECT_GE(source, boundary) << id;
  }
  // With one pool (share 0) the splits share people: the check above can fail.
  r.set = {"appearance.train_identity_share=0"};
  split = identities_by_split(resolve_config(r));
  std::vector<int> both;
  std::set_intersection(split["train"].begin(), split["train"].end(), split["test"].begin(),
                        split["test"].end(), std::back_inserter(both));
  EXPECT_FALSE(both.empty());
}

TEST(FrameBuilder, MissingHumanAssetNamesTheFile) {
  ConfigRequest r;
  r.set = {R"(appearance.humans=["assets/humans/does_not_exist.gltf"])"};
  const SceneConfig config = resolve_config(r);
  try {
    FrameBuilder builder(config);
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("does_not_exist.gltf"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace csrd
