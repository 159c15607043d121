// Detector model: determinism, `none` = ground truth, pifpaf noise statistics, sidecar ids.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <set>

#include "core/dataset_files.h"
#include "core/error.h"
#include "core/json_io.h"
#include "generator/detector_model.h"
#include "generator/scene_config.h"
#include "tests/generator/small_dataset.h"

namespace csrd {
namespace {

namespace fs = std::filesystem;

using csrd::testing::small_dataset;
std::vector<FrameAnnotation> frames() {
  const DatasetManifest m = read_dataset_manifest(small_dataset());
  return read_dataset_frames(small_dataset(), m, Split::all());
}

TEST(DetectModel, SameSeedSameBytesAndFramesAreIndependent) {
  const auto fs_ = frames();
  const DetectorParams p = detector_params_for_model("pifpaf", "test");
  std::vector<std::string> all;
  for (const auto& f : fs_)
    all.push_back(dump_json(to_json(simulate_frame_detections(f, p, 11).detections)));
  // Again, in reverse order and one frame alone: the same bytes.
  for (int i = static_cast<int>(fs_.size()) - 1; i >= 0; --i)
    EXPECT_EQ(dump_json(to_json(simulate_frame_detections(fs_[i], p, 11).detections)), all[i]);
  EXPECT_EQ(dump_json(to_json(simulate_frame_detections(fs_[3], p, 11).ids)),
            dump_json(to_json(simulate_frame_detections(fs_[3], p, 11).ids)));
  // Another seed changes the detections.
  EXPECT_NE(dump_json(to_json(simulate_frame_detections(fs_[0], p, 12).detections)), all[0]);
}

TEST(DetectModel, NoneIsTheGroundTruth) {
  const DetectorParams p = detector_params_for_model("none", "test");
  for (const auto& f : frames()) {
    const FrameDetectionResult r = simulate_frame_detections(f, p, 1);
    EXPECT_EQ(r.false_positives, 0);
    ASSERT_EQ(r.detections.views.size(), f.views.size());
    for (size_t vi = 0; vi < f.views.size(); ++vi) {
      const ViewAnnotation& va = f.views[vi];
      const ViewDetections& vd = r.detections.views[vi];
      EXPECT_EQ(vd.view, va.view);
      const std::vector<int>& ids = r.ids.ids_by_view.at(va.view);
      std::vector<const ViewSubjectAnnotation*> annotated;
      for (const auto& a : va.annotations) {
        Box b;
        if (detector_visible_box(a, f.find_camera(va.view)->camera, b)) annotated.push_back(&a);
      }
      ASSERT_EQ(vd.detections.size(), annotated.size());
      ASSERT_EQ(ids.size(), annotated.size());
      for (size_t i = 0; i < ids.size(); ++i) {
        // Scores tie or not, each id appears once and its detection is exactly its annotation.
        const auto it =
            std::find_if(annotated.begin(), annotated.end(),
                         [&](const ViewSubjectAnnotation* a) { return a->id == ids[i]; });
        ASSERT_NE(it, annotated.end());
        const ViewSubjectAnnotation& a = **it;
        const Detection& d = vd.detections[i];
        Box b;
        detector_visible_box(a, f.find_camera(va.view)->camera, b);
        for (int c = 0; c < 4; ++c) EXPECT_DOUBLE_EQ(d.bbox[c], b[c]);
        for (int j = 0; j < kNumCocoJoints; ++j) {
          const Keypoint& t = a.keypoints[j];
          const DetectedKeypoint& k = d.keypoints[j];
          if (t.vis == kOutsideImage) {
            EXPECT_EQ(k.conf, 0.0);
            continue;
          }
          EXPECT_DOUBLE_EQ(
              k.u, std::clamp(t.u, 0.0,
                              std::nextafter(double(f.find_camera(va.view)->camera.width), 0.0)));
          EXPECT_DOUBLE_EQ(
              k.v, std::clamp(t.v, 0.0,
                              std::nextafter(double(f.find_camera(va.view)->camera.height), 0.0)));
          EXPECT_EQ(k.conf, t.vis == kVisible ? 1.0 : 0.5);
        }
      }
      std::set<int> unique(ids.begin(), ids.end());
      EXPECT_EQ(unique.size(), ids.size());
    }
  }
}

// The visible-box model draws from its own stream: switching it on moves the boxes of
// detected people and nothing else (joints, scores, ids, order of equal-score detections
// aside), and with all its terms zero the box is exactly the visible box.
TEST(DetectModel, VisibleBoxNoiseMovesOnlyTheBoxes) {
  DetectorParams exact = detector_params_for_model("pifpaf", "test");
  exact.box_from_keypoints = 0;
  exact.duplicate_prob = 0.0, exact.false_positives_per_image = 0.0;
  DetectorParams noisy = exact;
  noisy.box_offset_x_frac = 0.01, noisy.box_offset_top_frac = 0.02;
  noisy.box_offset_bottom_frac = -0.02;
  noisy.box_sigma_x_frac = noisy.box_sigma_top_frac = noisy.box_sigma_bottom_frac = 0.04;
  noisy.box_sigma_occluded_scale = 1.0, noisy.box_outlier_prob = 0.05;
  noisy.box_outlier_sigma_scale = 3.0;
  int moved = 0, boxes = 0;
  for (const auto& f : frames()) {
    const FrameDetectionResult a = simulate_frame_detections(f, exact, 3);
    const FrameDetectionResult b = simulate_frame_detections(f, noisy, 3);
    ASSERT_EQ(a.detections.views.size(), b.detections.views.size());
    for (size_t v = 0; v < a.detections.views.size(); ++v) {
      const int view = a.detections.views[v].view;
      const auto& ids_a = a.ids.ids_by_view.at(view);
      const auto& ids_b = b.ids.ids_by_view.at(view);
      ASSERT_EQ(std::multiset<int>(ids_a.begin(), ids_a.end()),
                std::multiset<int>(ids_b.begin(), ids_b.end()));
      for (size_t i = 0; i < ids_a.size(); ++i) {
        const size_t k = std::find(ids_b.begin(), ids_b.end(), ids_a[i]) - ids_b.begin();
        const Detection& da = a.detections.views[v].detections[i];
        const Detection& db = b.detections.views[v].detections[k];
        for (int j = 0; j < kNumCocoJoints; ++j) {
          EXPECT_EQ(da.keypoints[j].u, db.keypoints[j].u);
          EXPECT_EQ(da.keypoints[j].v, db.keypoints[j].v);
          EXPECT_EQ(da.keypoints[j].conf, db.keypoints[j].conf);
        }
        EXPECT_EQ(da.bbox[4], db.bbox[4]);
        Box visible;
        const ViewSubjectAnnotation* truth = nullptr;
        for (const auto& va : f.views)
          if (va.view == view)
            for (const auto& ann : va.annotations)
              if (ann.id == ids_a[i]) truth = &ann;
        ASSERT_NE(truth, nullptr);
        const PinholeCamera& camera = f.find_camera(view)->camera;
        ASSERT_TRUE(detector_visible_box(*truth, camera, visible));
        for (int c = 0; c < 4; ++c) EXPECT_DOUBLE_EQ(da.bbox[c], visible[c]);
        ++boxes;
        moved += db.bbox[0] != da.bbox[0] || db.bbox[3] != da.bbox[3];
        EXPECT_LT(db.bbox[0], db.bbox[2]);
        EXPECT_LT(db.bbox[1], db.bbox[3]);
        EXPECT_GE(db.bbox[0], 0.0);
        EXPECT_LE(db.bbox[2], camera.width);
        EXPECT_GE(db.bbox[1], 0.0);
        EXPECT_LE(db.bbox[3], camera.height);
      }
    }
  }
  ASSERT_GT(boxes, 20);
  EXPECT_GT(moved, boxes / 2);
}

TEST(DetectModel, PifpafNoiseStatisticsAreInTheDocumentedRange) {
  const auto fs_ = frames();
  const DetectorParams p = detector_params_for_model("pifpaf", "test");
  DetectionStats stats;
  for (const auto& f : fs_) stats.add(simulate_frame_detections(f, p, 5));
  int missed = 0;
  for (const auto& [reason, n] : stats.misses) missed += n;
  const double miss_share = double(missed) / stats.people;
  const double drop_share = double(stats.joints_dropped) / stats.joints_in_image;
  std::printf("pifpaf: %d people, missed %.1f%%, median error %.2f px, dropped %.1f%%\n",
              stats.people, 100 * miss_share, stats.median_keypoint_error_px(), 100 * drop_share);
  // docs/detections.md: median 1.5-4 px, 10-30 % of in-image joints dropped, 3-25 % missed.
  EXPECT_GT(stats.median_keypoint_error_px(), 1.5);
  EXPECT_LT(stats.median_keypoint_error_px(), 4.0);
  EXPECT_GT(drop_share, 0.10);
  EXPECT_LT(drop_share, 0.30);
  EXPECT_GT(miss_share, 0.03);
  EXPECT_LT(miss_share, 0.25);

  // Without outliers and swaps, errors of visible joints over their sigma follow a
  // Rayleigh distribution: median sqrt(2 ln 2) = 1.177.
  DetectorParams q = p;
  q.outlier_prob = q.outlier_prob_overlap_1 = q.outlier_prob_overlap_2 = 0.0;
  q.swap_prob_front = q.swap_prob_side = q.swap_prob_back = 0.0;
  std::vector<double> ratios;
  for (const auto& f : fs_) {
    const FrameDetectionResult r = simulate_frame_detections(f, q, 6);
    for (const auto& person : r.people) {
      if (person.detection_index < 0) continue;
      const ViewAnnotation* va = nullptr;
      for (const auto& v : f.views)
        if (v.view == person.view) va = &v;
      const ViewSubjectAnnotation* a = nullptr;
      for (const auto& x : va->annotations)
        if (x.id == person.subject_id) a = &x;
      const PinholeCamera& cam = f.find_camera(person.view)->camera;
      const Detection& d = r.detections.find_view(person.view)->detections[person.detection_index];
      const double h = std::min(a->bbox_full[3] - a->bbox_full[1], 2.0 * cam.height);
      const double base = std::max(q.sigma_min_px, q.sigma_height_frac * h);
      for (int j = 0; j < kNumCocoJoints; ++j) {
        const Keypoint& t = a->keypoints[j];
        if (t.vis != kVisible || d.keypoints[j].conf <= 0.0) continue;
        const double by_group[] = {
            q.sigma_scale_head, q.sigma_scale_shoulders, q.sigma_scale_elbows, q.sigma_scale_wrists,
            q.sigma_scale_hips, q.sigma_scale_knees,     q.sigma_scale_ankles};
        const double scale = by_group[j <= kRightEar ? 0 : 1 + (j - kLeftShoulder) / 2];
        // Joints near the image border are clamped: skip them.
        if (t.u < 30 || t.v < 30 || t.u > cam.width - 30 || t.v > cam.height - 30) continue;
        ratios.push_back(std::hypot(d.keypoints[j].u - t.u, d.keypoints[j].v - t.v) /
                         (base * scale));
      }
    }
  }
  ASSERT_GT(ratios.size(), 500u);
  std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
  EXPECT_NEAR(ratios[ratios.size() / 2], 1.177, 0.08);
}

TEST(DetectModel, SidecarIdsNameAnnotatedSubjects) {
  DetectorParams p = detector_params_for_model("hard", "test");
  p.false_positives_per_image = 2.0;
  int fps = 0, nulls = 0;
  for (const auto& f : frames()) {
    const FrameDetectionResult r = simulate_frame_detections(f, p, 3);
    fps += r.false_positives;
    for (const auto& vd : r.detections.views) {
      const std::vector<int>& ids = r.ids.ids_by_view.at(vd.view);
      ASSERT_EQ(ids.size(), vd.detections.size());
      std::set<int> seen;
      for (size_t i = 0; i < ids.size(); ++i) {
        if (i > 0) {
          EXPECT_GE(vd.detections[i - 1].bbox[4], vd.detections[i].bbox[4]);  // sorted by score
        }
        if (ids[i] == 0) {
          ++nulls;
          continue;
        }
        EXPECT_TRUE(seen.insert(ids[i]).second);
        bool annotated = false;
        for (const auto& va : f.views)
          if (va.view == vd.view)
            for (const auto& a : va.annotations) annotated |= a.id == ids[i];
        EXPECT_TRUE(annotated);
      }
    }
  }
  EXPECT_EQ(nulls, fps);
  EXPECT_GT(fps, 0);
}

TEST(DetectModel, ParametersAreCheckedAndDocumented) {
  DetectorParams p = detector_params_for_model("pifpaf", "test");
  set_detector_param(p, "sigma_height_frac=0.02", "--set");
  EXPECT_DOUBLE_EQ(p.sigma_height_frac, 0.02);
  set_detector_param(p, "min_visible_joints=6", "--set");
  EXPECT_EQ(p.min_visible_joints, 6);
  EXPECT_THROW(set_detector_param(p, "no_such=1", "--set"), InputError);
  EXPECT_THROW(set_detector_param(p, "miss_prob=abc", "--set"), InputError);
  EXPECT_THROW(set_detector_param(p, "min_visible_joints=2.5", "--set"), InputError);
  EXPECT_THROW(detector_params_for_model("openpose", "test"), InputError);
  p.miss_prob = 1.5;
  EXPECT_THROW(validate_detector_params(p, "--set"), InputError);
  p.miss_prob = 0.1;
  EXPECT_NO_THROW(validate_detector_params(p, "--set"));
  p.false_positives_per_image = 1e9;  // would write files no reader accepts
  EXPECT_THROW(validate_detector_params(p, "--set"), InputError);
  const std::string md = detector_params_markdown();
  for (const auto& info : detector_param_infos())
    EXPECT_NE(md.find("`" + info.name + "`"), std::string::npos);
  // Logits and offsets are signed; a probability is not.
  p.false_positives_per_image = 0.5;
  p.recall_overlap_1 = -2.0, p.offset_ankles_frac = -0.02;
  EXPECT_NO_THROW(validate_detector_params(p, "--set"));
  p.duplicate_prob = -0.1;
  EXPECT_THROW(validate_detector_params(p, "--set"), InputError);
}

// One registry names the models: help, parameter tables and dispatch read it.
TEST(DetectModel, RegistryDrivesNamesTablesAndDispatch) {
  std::set<std::string> names;
  int real = 0;
  for (const DetectorModelInfo& m : detector_models()) {
    EXPECT_TRUE(names.insert(m.name).second) << m.name;
    EXPECT_FALSE(m.description.empty()) << m.name;
    EXPECT_NE(detector_models_help().find(m.name + " ("), std::string::npos) << m.name;
    EXPECT_EQ(is_real_detector_model(m.name), m.kind == DetectorModelKind::kReal) << m.name;
    if (m.kind == DetectorModelKind::kReal) {
      ++real;
      // The real detector runs on images; it has no simulation parameters.
      EXPECT_THROW(detector_params_for_model(m.name, "test"), InputError);
    } else {
      EXPECT_EQ(detector_params_for_model(m.name, "test").model, m.name);
    }
  }
  EXPECT_EQ(real, 1);
  EXPECT_EQ(detector_model_names().back(), "real");
  EXPECT_FALSE(is_real_detector_model("movenet"));
  EXPECT_FALSE(is_real_detector_model("real.json"));
  // The parameter table has a column per model with parameters, in registry order.
  const std::string md = detector_params_markdown();
  const std::string header = md.substr(0, md.find('\n'));
  EXPECT_EQ(header, "| parameter | unit | none | pifpaf | hard | movenet | meaning |");
}

// docs/detections.md carries the parameter table as `csrd detect --params` prints it.
TEST(DetectModel, DocumentedParameterTableIsCurrent) {
  const std::filesystem::path doc = data_dir() / "docs" / "detections.md";
  std::ifstream in(doc);
  ASSERT_TRUE(in) << doc;
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find(detector_params_markdown()), std::string::npos)
      << doc << " is stale: paste the output of `csrd detect --params` into it";
}

// The shipped calibration reads, validates and round-trips through its JSON; a file
// missing a parameter or naming an unknown one is refused with the field named.
TEST(DetectModel, CalibrationFilesRoundTripAndBadOnesAreNamed) {
  const DetectorParams movenet = detector_params_for_model("movenet", "test");
  EXPECT_EQ(movenet.model, "movenet");
  EXPECT_EQ(movenet.recall_model, 1);
  const Json j = detector_params_json(movenet);
  const DetectorParams back = detector_params_from_json(j, "mem.json");
  for (const auto& info : detector_param_infos())
    EXPECT_EQ(detector_param_value(back, info.name), detector_param_value(movenet, info.name))
        << info.name;
  Json missing = j;
  missing.erase("swap_prob_side");
  try {
    detector_params_from_json(missing, "mem.json");
    ADD_FAILURE() << "a missing parameter was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/params/swap_prob_side"), std::string::npos) << e.what();
  }
  Json unknown = j;
  unknown["sigma_scale_face"] = 0.8;  // the name before the per-group scales
  EXPECT_THROW(detector_params_from_json(unknown, "mem.json"), InputError);
  Json not_number = j;
  not_number["recall_bias"] = "high";
  EXPECT_THROW(detector_params_from_json(not_number, "mem.json"), InputError);
  EXPECT_THROW(detector_params_for_model("/no/such/calibration.json", "test"), InputError);
}

// The recall model is the logistic of its terms: analytic values.
TEST(DetectModel, RecallModelIsTheLogisticOfItsTerms) {
  DetectorParams p = detector_params_for_model("pifpaf", "test");
  p.recall_model = 1;
  PersonViewContext c;
  c.visible_height_px = 100.0, c.visible_fraction = 1.0;
  EXPECT_DOUBLE_EQ(recall_probability(p, c), 0.5);  // every term zero
  p.recall_bias = std::log(3.0);
  EXPECT_NEAR(recall_probability(p, c), 0.75, 1e-12);
  p.recall_overlap_2 = -std::log(3.0);
  c.overlapping_people = 1;
  EXPECT_NEAR(recall_probability(p, c), 0.75, 1e-12);  // one other person: not this term
  c.overlapping_people = 3;
  EXPECT_NEAR(recall_probability(p, c), 0.5, 1e-12);
  c.overlapping_people = 0;
  p.recall_log_height = 1.0;
  c.visible_height_px = 100.0 * std::exp(1.0);
  EXPECT_NEAR(recall_probability(p, c), 1.0 / (1.0 + 1.0 / (3.0 * std::exp(1.0))), 1e-12);
  c.visible_height_px = 40.0;
  p.recall_log_height = 0.0, p.recall_height_lt50 = -std::log(3.0);
  EXPECT_NEAR(recall_probability(p, c), 0.5, 1e-12);
}

}  // namespace
}  // namespace csrd
