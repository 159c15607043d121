// How any detections (simulated or from a real detector) compare with a dataset's ground
// truth, bucketed the way detectors fail: recall by visible-box height, visible fraction and
// crowding; left/right swaps by which way the person faces the camera; keypoint error and
// confidence per joint group for visible and occluded joints, and how often the face is
// reported confidently by facing; dropped joints; false positives split into
// duplicates (on an annotated person) and background. `csrd stats --detections` prints it,
// two files side by side with `--against`. Matching comes from the detections' id sidecar.
#pragma once

#include <array>
#include <map>
#include <string>
#include <vector>

#include "core/annotation.h"
#include "core/detections.h"
#include "core/json_io.h"
#include "core/person_view_context.h"
#include "eval/dataset_statistics.h"

namespace csrd {

struct RateCount {
  int hits = 0, total = 0;
  double percent() const;  // NaN when total = 0
  void add(bool hit) { hits += hit, ++total; }
};

struct DetectionStatistics {
  std::string name;
  int frames = 0, images = 0;
  int people = 0;  // annotated people of the images (a visible box)
  int detections = 0, false_positives = 0;
  int duplicates = 0;  // false positives on an annotated person (box IoU >= 0.3)
  RateCount recall;
  // Clean: visible box >= 50 px tall, at least half visible, not cut by the image border.
  RateCount recall_clean;
  std::array<RateCount, 3> recall_clean_by_overlap;  // 0, 1, >= 2 other people on the box
  std::array<RateCount, 4> recall_by_height;         // < 50, 50-100, 100-200, >= 200 px
  std::array<RateCount, 4> recall_by_visible;        // < 25, 25-50, 50-75, >= 75 % visible
  // Detected people whose shoulders and hips fit another annotated person of the image
  // better than their own (either order): in a crowd the detector took someone else's
  // body. They are not counted as swaps.
  RateCount on_other_person;
  // Detected people whose shoulders and hips fit the ground truth better left/right
  // swapped; by facing: front (the person faces the camera within 45 deg), side, back.
  RateCount swapped;
  std::array<RateCount, 3> swapped_by_facing;
  // People facing the camera, >= 90 % visible and less: how a person looks against crowding.
  std::array<RateCount, 2> swapped_front_by_visibility;
  struct JointErrors {
    Distribution visible, occluded;  // pixel error of detected joints with vis 2 / vis 1
  };
  std::map<std::string, JointErrors> joint_error_px;  // by joint group, in kJointGroups order
  Distribution joint_error_visible_px;                // every group, vis 2
  // The confidence of detected joints with vis 2 / vis 1, by joint group: what a network
  // reading the confidences learns from, and what a simulated detector must reproduce.
  std::map<std::string, JointErrors> joint_conf;
  // Detected people whose nose has confidence >= 0.5, by facing (front, side, back): the
  // cue for front against back that the confidences carry.
  std::array<RateCount, 3> nose_confident_by_facing;
  RateCount dropped_joints;  // in-image joints (vis >= 1) of detected people not detected
  // Detected people's boxes against their visible boxes: IoU, and height over visible height.
  Distribution box_iou_visible, box_height_ratio;
  double precision_percent() const;
  double false_positives_per_image() const;
};

// Clean: visible box >= 50 px tall, at least half visible, not cut by the image border.
bool is_clean(const PersonViewContext& c);

// Whether a detection's shoulders and hips fit the truth better left/right swapped: +1
// swapped, 0 not, -1 undecidable (no pair with both joints detected and >= 4 px apart in
// truth).
int left_right_swap_decision(const ViewSubjectAnnotation& truth, const Detection& detection);
// Whether the detection's shoulders and hips (in the better of the two orders, per usable
// pair) fit another person of `view` better than view.annotations[person].
bool keypoints_on_other_person(const ViewAnnotation& view, size_t person,
                               const Detection& detection);

// Joint groups of the tables: head (nose, eyes, ears), shoulders, elbows, wrists, hips,
// knees, ankles.
const std::vector<std::pair<std::string, std::vector<int>>>& joint_groups();

// InputError when a detected frame is missing from `frames` or the sidecar lacks a frame.
DetectionStatistics detection_statistics(const std::vector<FrameAnnotation>& frames,
                                         const DetectionSet& detections, const DetectionIdSet& ids,
                                         const std::string& name);

// A text table, one column per set of statistics.
std::string detection_statistics_table(const std::vector<DetectionStatistics>& columns);
Json to_json(const DetectionStatistics& s);

}  // namespace csrd
