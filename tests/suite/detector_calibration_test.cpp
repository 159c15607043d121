// The detector calibration recovers a simulated detector's parameters from its own output:
// a "real" detector with known recall terms, facing-dependent swaps, joint offsets and
// duplicates is simulated on generated frames, calibrated against, and the fit must give
// those terms back.
#include "suite/detector_calibration.h"

#include <gtest/gtest.h>

#include "core/dataset_files.h"
#include "core/dataset_manifest.h"
#include "core/error.h"
#include "core/split.h"
#include "tests/generator/small_dataset.h"

namespace csrd {
namespace {

std::vector<FrameAnnotation> calibration_frames() {
  ConfigRequest r;
  r.preset = "csrd5";
  r.frames = 40;
  GenerateOptions options;
  options.images = false;
  const std::filesystem::path dir =
      csrd::testing::generated_once(resolve_config(r), options, "csrd_calibration_");
  return read_dataset_frames(dir, read_dataset_manifest(dir), Split::all());
}

DetectorParams known_detector() {
  DetectorParams p = detector_params_for_model("pifpaf", "test");
  p.model = "known";
  p.min_box_height_px = 0.0, p.min_visible_fraction = 0.0, p.min_visible_joints = 0;
  p.miss_prob = 0.0, p.min_detected_joints = 1, p.instance_threshold = 0.0;
  p.recall_model = 1;
  p.recall_bias = 1.0, p.recall_log_height = 1.5;
  p.recall_overlap_1 = -1.0, p.recall_overlap_2 = -2.0, p.recall_truncated = -1.0;
  p.swap_prob_front = 0.15, p.swap_prob_side = 0.05, p.swap_prob_back = 0.30;
  p.offset_knees_frac = 0.02, p.offset_ankles_frac = -0.015;
  p.duplicate_prob = 0.1;
  p.false_positives_per_image = 0.5;
  p.outlier_prob = 0.01, p.outlier_prob_overlap_1 = 0.05, p.outlier_prob_overlap_2 = 0.15;
  p.occluded_scale_overlap_2 = 3.0;
  p.box_from_keypoints = 0;
  p.box_offset_x_frac = 0.01, p.box_offset_top_frac = 0.03, p.box_offset_bottom_frac = -0.02;
  p.box_sigma_x_frac = 0.03, p.box_sigma_top_frac = 0.04, p.box_sigma_bottom_frac = 0.05;
  p.box_outlier_prob = 0.05, p.box_outlier_sigma_scale = 4.0;
  return p;
}

TEST(DetectorCalibration, RecoversAKnownSimulatedDetector) {
  const std::vector<FrameAnnotation> frames = calibration_frames();
  const DetectorParams truth = known_detector();
  DatasetDetections real = simulate_dataset_detections(frames, truth, 5);
  DetectorFitSet set{frames, real.detections, real.ids};
  DetectorCalibrationOptions options;
  const DetectorCalibration c = calibrate_detector({set}, options);
  const DetectorParams& fit = c.params;
  EXPECT_EQ(fit.model, "movenet");
  EXPECT_EQ(fit.recall_model, 1);
  EXPECT_NEAR(fit.swap_prob_front, truth.swap_prob_front, 0.06);
  EXPECT_NEAR(fit.swap_prob_back, truth.swap_prob_back, 0.08);
  EXPECT_LT(fit.swap_prob_side, 0.12);
  EXPECT_NEAR(fit.offset_knees_frac, truth.offset_knees_frac, 0.004);
  EXPECT_NEAR(fit.offset_ankles_frac, truth.offset_ankles_frac, 0.004);
  EXPECT_NEAR(fit.offset_head_frac, 0.0, 0.004);
  EXPECT_NEAR(fit.duplicate_prob, truth.duplicate_prob, 0.05);
  EXPECT_NEAR(fit.false_positives_per_image, truth.false_positives_per_image, 0.2);
  EXPECT_NEAR(fit.visible_drop_prob, truth.visible_drop_prob, 0.02);
  EXPECT_NEAR(fit.occluded_drop_prob, truth.occluded_drop_prob, 0.05);
  // Boxes: a box detector's edges around the visible box, with a heavy tail.
  EXPECT_EQ(fit.box_from_keypoints, 0);
  EXPECT_NEAR(fit.box_offset_x_frac, truth.box_offset_x_frac, 0.003);
  EXPECT_NEAR(fit.box_offset_top_frac, truth.box_offset_top_frac, 0.004);
  EXPECT_NEAR(fit.box_offset_bottom_frac, truth.box_offset_bottom_frac, 0.005);
  EXPECT_NEAR(fit.box_sigma_x_frac, truth.box_sigma_x_frac, 0.15 * truth.box_sigma_x_frac);
  EXPECT_NEAR(fit.box_sigma_top_frac, truth.box_sigma_top_frac, 0.15 * truth.box_sigma_top_frac);
  EXPECT_NEAR(fit.box_sigma_bottom_frac, truth.box_sigma_bottom_frac,
              0.15 * truth.box_sigma_bottom_frac);
  EXPECT_NEAR(fit.box_outlier_prob, truth.box_outlier_prob, 0.03);
  EXPECT_GT(fit.box_outlier_sigma_scale, 2.5);
  EXPECT_NEAR(c.simulated.box_iou_visible.median, c.real.box_iou_visible.median, 0.02);
  // Crowds: more far-off joints, worse occluded joints.
  EXPECT_LT(fit.outlier_prob, fit.outlier_prob_overlap_1);
  EXPECT_LT(fit.outlier_prob_overlap_1, fit.outlier_prob_overlap_2);
  EXPECT_GT(fit.occluded_scale_overlap_2, 1.8);
  EXPECT_LT(fit.occluded_scale_overlap_1, 1.5);
  // Crowding lowers recall in the fit as it does in the truth.
  EXPECT_LT(fit.recall_overlap_2, fit.recall_overlap_1);
  EXPECT_LT(fit.recall_overlap_1, -0.4);
  EXPECT_GT(fit.recall_log_height, 0.5);
  // The fitted model's output on another seed reads like the truth's.
  const DatasetDetections again = simulate_dataset_detections(frames, fit, 9);
  const DetectionStatistics a = detection_statistics(frames, real.detections, real.ids, "truth");
  const DetectionStatistics b = detection_statistics(frames, again.detections, again.ids, "fit");
  EXPECT_NEAR(a.recall.percent(), b.recall.percent(), 3.0);
  EXPECT_NEAR(a.swapped.percent(), b.swapped.percent(), 4.0);
  EXPECT_NEAR(a.joint_error_visible_px.median, b.joint_error_visible_px.median,
              0.15 * a.joint_error_visible_px.median);
  // Two sets with colliding frame numbers are kept apart.
  const DetectorCalibration twice = calibrate_detector({set, set}, options);
  EXPECT_EQ(twice.real.frames, 2 * c.real.frames);
  EXPECT_EQ(twice.real.people, 2 * c.real.people);
}

TEST(DetectorCalibration, TooFewPeopleIsAnInputError) {
  std::vector<FrameAnnotation> frames = calibration_frames();
  frames.resize(1);
  DatasetDetections none;  // no detections at all
  DetectorFitSet set{frames, none.detections, none.ids};
  EXPECT_THROW(calibrate_detector({set}, DetectorCalibrationOptions()), InputError);
}

}  // namespace
}  // namespace csrd
