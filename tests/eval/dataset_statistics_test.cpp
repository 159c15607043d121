// Dataset statistics on a hand-made two-frame dataset whose every number is known.
#include "eval/dataset_statistics.h"

#include <gtest/gtest.h>

namespace csrd {
namespace {

ViewSubjectAnnotation person(int id, double height_px, std::optional<double> fraction = {}) {
  ViewSubjectAnnotation a;
  a.id = id;
  a.bbox_full = {100, 100, 130, 100 + height_px};
  if (fraction) {
    a.bbox_visible = Box{100, 100, 130, 100 + height_px};
    a.visible_fraction = fraction;
  }
  return a;
}

FrameAnnotation frame_one() {
  FrameAnnotation f;
  f.frame = 0;
  CameraAnnotation c1, c2;
  c1.view = 1, c1.position = Vec3(0, 0, 1.6), c1.yaw_deg = 0;
  c2.view = 2, c2.position = Vec3(6, 8, 1.6), c2.yaw_deg = 90;
  f.cameras = {c1, c2};
  for (int id = 1; id <= 4; ++id) {
    SubjectAnnotation s;
    s.id = id;
    s.position = Vec2(3.0 * id, 4.0 * id);  // 5 m per id from camera 1
    s.is_camera_wearer = id <= 2;
    f.subjects.push_back(s);
  }
  ViewAnnotation v1, v2;
  v1.view = 1;
  v1.annotations = {person(1, 40), person(2, 120), person(3, 250)};
  v2.view = 2;
  v2.annotations = {person(2, 80, 0.5), person(3, 160, 1.0)};
  f.views = {v1, v2};
  return f;
}

FrameAnnotation frame_two() {
  FrameAnnotation f = frame_one();
  f.frame = 1;
  f.cameras[1].yaw_deg = -170;  // 170 deg from camera 1: the difference wraps
  f.views[1].annotations.clear();
  return f;
}

TEST(DatasetStatistics, DistributionQuantilesByNearestRank) {
  std::vector<double> v;
  for (int i = 10; i >= 1; --i) v.push_back(i);
  const Distribution d = distribution_of(v);
  EXPECT_EQ(d.count, 10u);
  EXPECT_DOUBLE_EQ(d.mean, 5.5);
  EXPECT_DOUBLE_EQ(d.min, 1);
  EXPECT_DOUBLE_EQ(d.p10, 1);
  EXPECT_DOUBLE_EQ(d.median, 5);
  EXPECT_DOUBLE_EQ(d.p90, 9);
  EXPECT_DOUBLE_EQ(d.max, 10);
  EXPECT_TRUE(std::isnan(distribution_of({}).median));
}

TEST(DatasetStatistics, CountsSharingSizesAndGeometryOfAKnownDataset) {
  DatasetManifest m;
  m.dataset_id = "csrd2-test";
  m.preset = "csrd2";
  m.has_images = true;
  const DatasetStatistics s = compute_dataset_statistics(m, {frame_one(), frame_two()});
  EXPECT_EQ(s.frames, 2);
  EXPECT_EQ(s.views, 2);
  EXPECT_EQ(s.fpv_images, 4);
  EXPECT_EQ(s.top_images, 2);
  EXPECT_EQ(s.annotations, 3 + 2 + 3 + 0);
  EXPECT_DOUBLE_EQ(s.annotations_per_image.mean, 8.0 / 4.0);
  EXPECT_DOUBLE_EQ(s.subjects_per_frame.mean, 4);
  EXPECT_DOUBLE_EQ(s.wearers_per_frame.mean, 2);
  EXPECT_DOUBLE_EQ(s.walkers_per_frame.mean, 2);
  // Frame 1: subject 1 in one view, 2 and 3 in both, 4 in none; frame 2: 1-3 in view 1.
  ASSERT_EQ(s.seen_in_k_views.size(), 3u);
  EXPECT_DOUBLE_EQ(s.seen_in_k_views[0], 2.0 / 8.0);
  EXPECT_DOUBLE_EQ(s.seen_in_k_views[1], 4.0 / 8.0);
  EXPECT_DOUBLE_EQ(s.seen_in_k_views[2], 2.0 / 8.0);
  EXPECT_DOUBLE_EQ(s.shared_per_pair.mean, 1.0);  // 2 shared, then 0
  ASSERT_EQ(s.shared_by_pair.count("1-2"), 1u);
  EXPECT_DOUBLE_EQ(s.shared_by_pair.at("1-2").max, 2);
  EXPECT_DOUBLE_EQ(s.share_of_pairs_with_at_most_4_shared, 1.0);
  // Heights 40, 120, 250 (twice) and 80, 160: buckets < 50, 50-100, 100-200, >= 200.
  EXPECT_DOUBLE_EQ(s.height_buckets[0], 2.0 / 8.0);
  EXPECT_DOUBLE_EQ(s.height_buckets[1], 1.0 / 8.0);
  EXPECT_DOUBLE_EQ(s.height_buckets[2], 3.0 / 8.0);
  EXPECT_DOUBLE_EQ(s.height_buckets[3], 2.0 / 8.0);
  EXPECT_EQ(s.visible_fraction.count, 2u);
  EXPECT_DOUBLE_EQ(s.visible_fraction.mean, 0.75);
  // Camera 1 sees subjects at 5, 10, 15 m (both frames); camera 2 at (6, 8) sees subject
  // 2 at (6, 8): 0 m, and subject 3 at (9, 12): 5 m.
  EXPECT_DOUBLE_EQ(s.distance_m.min, 0.0);
  EXPECT_DOUBLE_EQ(s.distance_m.max, 15.0);
  EXPECT_DOUBLE_EQ(s.distance_m.mean, (2 * (5 + 10 + 15) + 0 + 5) / 8.0);
  EXPECT_DOUBLE_EQ(s.camera_baseline_m.mean, 10.0);
  EXPECT_DOUBLE_EQ(s.camera_angle_deg.min, 90.0);
  EXPECT_DOUBLE_EQ(s.camera_angle_deg.max, 170.0);
}

TEST(DatasetStatistics, PaperRowsForThePresetsAndTheirTable) {
  const auto ii = paper_dataset_statistics("csrd2");
  ASSERT_TRUE(ii);
  EXPECT_EQ(ii->name, "CSRD-II");
  EXPECT_EQ(ii->annotations, 51000);
  EXPECT_EQ(ii->frames, 2000);
  const auto v = paper_dataset_statistics("csrd5");
  ASSERT_TRUE(v);
  EXPECT_EQ(v->views, 5);
  EXPECT_EQ(v->annotations, 97000);
  EXPECT_FALSE(paper_dataset_statistics("mine"));

  DatasetManifest m;
  m.dataset_id = "csrd5-test";
  m.preset = "csrd5";
  const DatasetStatistics s = compute_dataset_statistics(m, {frame_one()});
  const std::string text = statistics_text(s);
  EXPECT_NE(text.find("paper (CSRD-V)"), std::string::npos);
  EXPECT_NE(text.find("19.4"), std::string::npos);  // 97K annotations over 1,000 x 5 images
  const Json j = to_json(s);
  EXPECT_EQ(j.at("paper").at("annotations").get<int>(), 97000);
  EXPECT_EQ(j.at("annotations").get<int>(), 5);
  EXPECT_TRUE(j.at("visible_fraction").at("median").is_number());
}

}  // namespace
}  // namespace csrd
