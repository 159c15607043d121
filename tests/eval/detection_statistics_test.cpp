// Detection statistics on a hand-made view whose every number is known: a perfect
// detection, a left/right-swapped one, a missed person, a duplicate and a background false
// positive.
#include "eval/detection_statistics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"

namespace csrd {
namespace {

// A person 100 px tall standing at x0, joints on a simple upright skeleton whose left side
// is at larger u (as seen from the front).
ViewSubjectAnnotation person(int id, double x0) {
  ViewSubjectAnnotation a;
  a.id = id;
  a.bbox_full = {x0, 100, x0 + 40, 200};
  a.bbox_visible = a.bbox_full;
  a.visible_fraction = 1.0;
  for (int j = 0; j < kNumCocoJoints; ++j) {
    const bool left = j % 2 == 1;  // COCO: odd = left, even = right (after the nose)
    a.keypoints[j] = {x0 + 20 + (j == 0 ? 0 : left ? 8 : -8), 105 + 5.5 * j, kVisible};
  }
  a.keypoints[9].vis = kOccluded;  // left wrist behind the body
  return a;
}

Detection detection_of(const ViewSubjectAnnotation& a, bool swap_sides) {
  Detection d;
  d.bbox = {a.bbox_full[0], a.bbox_full[1], a.bbox_full[2], a.bbox_full[3], 0.9};
  for (int j = 0; j < kNumCocoJoints; ++j) {
    int source = j;
    if (swap_sides && j > 0) source = j % 2 == 1 ? j + 1 : j - 1;
    d.keypoints[j] = {a.keypoints[source].u, a.keypoints[source].v, 0.8};
  }
  return d;
}

// Frame `number` with one 640x480 camera (view 1) at the origin and subjects 1..n ten
// metres ahead; yaw_deg[i] is subject i+1's facing (180 = towards the camera).
FrameAnnotation frame_facing(int number, const std::vector<double>& yaw_deg) {
  FrameAnnotation f;
  f.frame = number;
  CameraAnnotation cam;
  cam.view = 1;
  cam.position = Vec3(0, 0, 1.6);
  cam.camera.width = 640, cam.camera.height = 480;
  f.cameras = {cam};
  for (size_t i = 0; i < yaw_deg.size(); ++i) {
    SubjectAnnotation s;
    s.id = static_cast<int>(i) + 1;
    s.position = Vec2(10, 0.1 * static_cast<double>(i));
    s.yaw_deg = yaw_deg[i];
    f.subjects.push_back(s);
  }
  return f;
}

TEST(DetectionStatistics, CountsEveryKindOfSuccessAndFailure) {
  // Subjects 1 and 2 face the camera (at the origin), 3 turns its back.
  FrameAnnotation f = frame_facing(7, {180, 180, 0});
  ViewAnnotation v;
  v.view = 1;
  v.annotations = {person(1, 100), person(2, 300), person(3, 500)};
  v.annotations[1].visible_fraction = 0.6;  // the swapped one is partly hidden
  f.views = {v};

  FrameDetections fd;
  fd.frame = 7;
  ViewDetections vd;
  vd.view = 1;
  vd.detections.push_back(detection_of(v.annotations[0], false));  // subject 1
  Detection swapped = detection_of(v.annotations[1], true);        // subject 2, swapped
  swapped.keypoints[15].conf = 0;                                  // and an ankle dropped
  swapped.keypoints[kNose].conf = 0.3;                             // a face seen unsurely
  swapped.keypoints[kLeftWrist].conf = 0.2;                        // the occluded wrist guessed
  vd.detections.push_back(swapped);
  Detection duplicate = detection_of(v.annotations[0], false);  // a second box on subject 1
  vd.detections.push_back(duplicate);
  Detection background;
  background.bbox = {10, 10, 30, 60, 0.4};
  vd.detections.push_back(background);
  fd.views = {vd};
  DetectionSet dets;
  dets.frames[7] = fd;
  DetectionIdSet ids;
  ids.frames[7].frame = 7;
  ids.frames[7].ids_by_view[1] = {1, 2, 0, 0};

  const DetectionStatistics s = detection_statistics({f}, dets, ids, "test");
  EXPECT_EQ(s.images, 1);
  EXPECT_EQ(s.people, 3);
  EXPECT_EQ(s.detections, 4);
  EXPECT_EQ(s.false_positives, 2);
  EXPECT_EQ(s.duplicates, 1);
  EXPECT_DOUBLE_EQ(s.precision_percent(), 50.0);
  EXPECT_EQ(s.recall.hits, 2);
  EXPECT_EQ(s.recall.total, 3);
  EXPECT_EQ(s.recall_by_height[2].total, 3);  // all 100 px tall: the 100-200 bucket
  EXPECT_EQ(s.swapped.hits, 1);
  EXPECT_EQ(s.swapped.total, 2);
  EXPECT_EQ(s.swapped_by_facing[0].hits, 1);  // both detected people face the camera
  EXPECT_EQ(s.swapped_by_facing[0].total, 2);
  EXPECT_EQ(s.swapped_by_facing[2].total, 0);           // the back-turned one was missed
  EXPECT_EQ(s.swapped_front_by_visibility[0].hits, 0);  // unhidden: not swapped
  EXPECT_EQ(s.swapped_front_by_visibility[0].total, 1);
  EXPECT_EQ(s.swapped_front_by_visibility[1].hits, 1);  // 60 % visible: swapped
  EXPECT_EQ(s.swapped_front_by_visibility[1].total, 1);
  EXPECT_EQ(s.dropped_joints.hits, 1);
  EXPECT_EQ(s.dropped_joints.total, 34);
  // The perfect detection has zero error; the swapped one 16 px on every lateral joint.
  const auto& shoulders = s.joint_error_px.at("shoulders");
  EXPECT_EQ(shoulders.visible.count, 4u);
  EXPECT_DOUBLE_EQ(shoulders.visible.min, 0.0);
  EXPECT_NEAR(shoulders.visible.max, std::hypot(16.0, 5.5), 1e-9);
  EXPECT_EQ(s.joint_error_px.at("wrists").occluded.count, 2u);  // the left wrists, vis 1
  // Confidences by the truth's visibility: the occluded wrists 0.8 and 0.2 (swapped, the
  // detection's left wrist sits on the visible right one, but its vis is the annotation's).
  const auto& wrists = s.joint_conf.at("wrists");
  EXPECT_EQ(wrists.occluded.count, 2u);
  EXPECT_DOUBLE_EQ(wrists.occluded.min, 0.2);
  EXPECT_DOUBLE_EQ(wrists.occluded.max, 0.8);
  EXPECT_DOUBLE_EQ(wrists.visible.min, 0.8);
  EXPECT_DOUBLE_EQ(s.joint_conf.at("head").visible.min, 0.3);
  // Both detected people face the camera; one nose is reported with 0.8, the other 0.3.
  EXPECT_EQ(s.nose_confident_by_facing[0].hits, 1);
  EXPECT_EQ(s.nose_confident_by_facing[0].total, 2);
  EXPECT_EQ(s.nose_confident_by_facing[2].total, 0);
  const std::string table = detection_statistics_table({s, s});
  EXPECT_NE(table.find("left/right swapped, all"), std::string::npos);
  EXPECT_NE(table.find("nose confidence >= 0.5, facing the camera"), std::string::npos);
  EXPECT_NE(table.find("50.0 % (2)"), std::string::npos) << table;
}

// In a crowd a top-down detector may put a person's keypoints on the body of someone next
// to them; that reads nobody's left and right, so it is counted apart, not as a swap.
TEST(DetectionStatistics, KeypointsOnAnotherPersonAreNotSwaps) {
  ViewAnnotation v;
  v.view = 1;
  v.annotations = {person(1, 100), person(2, 112)};  // 2 stands 12 px right of 1
  // 1's box with the keypoints of 2, who has turned away (its left on the image's left):
  // seen against 1, they fit better mirrored, which the swap test alone calls a swap.
  Detection d = detection_of(v.annotations[1], true);
  EXPECT_EQ(left_right_swap_decision(v.annotations[0], d), 1);
  EXPECT_TRUE(keypoints_on_other_person(v, 0, d));
  EXPECT_FALSE(keypoints_on_other_person(v, 1, d));
  // A real swap stays a swap: mirrored keypoints of 1 are nearer 1 than 2.
  const Detection mirrored = detection_of(v.annotations[0], true);
  EXPECT_EQ(left_right_swap_decision(v.annotations[0], mirrored), 1);
  EXPECT_FALSE(keypoints_on_other_person(v, 0, mirrored));
  // Someone hidden behind (torso not visible) does not claim the keypoints.
  for (int j : {5, 6, 11, 12}) v.annotations[1].keypoints[j].vis = kOccluded;
  EXPECT_FALSE(keypoints_on_other_person(v, 0, d));

  // Through the statistics: the detection matched to 1 sits on 2; both face the camera.
  FrameAnnotation f = frame_facing(3, {180, 180});
  v.annotations = {person(1, 100), person(2, 112)};
  f.views = {v};
  FrameDetections fd;
  fd.frame = 3;
  ViewDetections vd;
  vd.view = 1;
  vd.detections = {d};
  fd.views = {vd};
  DetectionSet dets;
  dets.frames[3] = fd;
  DetectionIdSet ids;
  ids.frames[3].frame = 3;
  ids.frames[3].ids_by_view[1] = {1};
  const DetectionStatistics st = detection_statistics({f}, dets, ids, "test");
  EXPECT_EQ(st.on_other_person.hits, 1);
  EXPECT_EQ(st.on_other_person.total, 1);
  EXPECT_EQ(st.swapped.total, 0);
  EXPECT_EQ(st.swapped_by_facing[0].total, 0);
}

TEST(DetectionStatistics, FramesMissingFromTheDatasetOrSidecarAreErrors) {
  DetectionSet dets;
  dets.frames[3].frame = 3;
  DetectionIdSet ids;
  EXPECT_THROW(detection_statistics({}, dets, ids, "x"), InputError);
  FrameAnnotation f;
  f.frame = 3;
  EXPECT_THROW(detection_statistics({f}, dets, ids, "x"), InputError);
}

}  // namespace
}  // namespace csrd
