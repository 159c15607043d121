// Consistency of a generated dataset with images: annotations, id buffers and depth
// maps agree (checked on generated frames at reduced resolution).
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "core/annotation.h"
#include "core/dataset_manifest.h"
#include "core/json_io.h"
#include "generator/dataset_writer.h"
#include "generator/frame_builder.h"
#include "generator/image_io.h"

namespace csrd {
namespace {

namespace fs = std::filesystem;

SceneConfig small_rendered_config() {
  ConfigRequest r;
  r.preset = "csrd5";
  r.frames = 4;
  r.set = {"image.width=320", "image.height=240"};
  return resolve_config(r);
}

fs::path generate_into(const std::string& name, int threads) {
  const fs::path out = fs::temp_directory_path() / ("csrd_rendered_" + name);
  fs::remove_all(out);
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  GenerateOptions o;
  o.out = out;
  o.images = true;
  generate_dataset(small_rendered_config(), o);
  return out;
}

TEST(RenderedDataset, AnnotationsIdBuffersAndDepthAgree) {
  const fs::path root = generate_into("consistency", 2);
  const DatasetManifest manifest = read_dataset_manifest(root);
  ASSERT_EQ(manifest.frames.size(), 4u);
  const SceneConfig config = small_rendered_config();
  const FrameBuilder builder(config);
  int visible_keypoints = 0, on_own_pixel = 0, depth_checked = 0, depth_close = 0;
  std::vector<double> depth_errors;
  for (const auto& mf : manifest.frames) {
    EXPECT_EQ(mf.files_sha256.size(), 1u + 3u * (config.views + 1));
    const FrameAnnotation f = read_frame_annotation(frame_annotation_path(root, mf.frame));
    const BuiltFrame built = builder.build(mf.frame);  // for the joints' local radius
    for (const auto& view : f.views) {
      const std::string folder = "view" + std::to_string(view.view);
      std::vector<uint16_t> ids;
      std::vector<float> depth;
      const ImageSize size =
          read_ids_png(root / "ids" / folder / (frame_stem(mf.frame) + ".png"), ids);
      read_depth_exr(root / "depth" / folder / (frame_stem(mf.frame) + ".exr"), depth);
      ASSERT_EQ(size.width, 320);
      ASSERT_EQ(size.height, 240);
      std::map<int, int> pixels;
      for (uint16_t id : ids)
        if (id) ++pixels[id];
      std::set<int> annotated;
      for (const auto& a : view.annotations) annotated.insert(a.id);
      for (const auto& [id, n] : pixels)
        EXPECT_TRUE(annotated.count(id)) << "frame " << mf.frame << " view " << view.view << ": id "
                                         << id << " has " << n << " pixels but no annotation";
      const CameraAnnotation* cam = f.find_camera(view.view);
      for (const auto& a : view.annotations) {
        EXPECT_GT(pixels[a.id], 0) << "annotated subject " << a.id << " has no id pixel";
        ASSERT_TRUE(a.bbox_visible && a.visible_fraction);
        const Box& v = *a.bbox_visible;
        EXPECT_GE(v[0], std::max(0.0, a.bbox_full[0]) - 1e-9);
        EXPECT_GE(v[1], std::max(0.0, a.bbox_full[1]) - 1e-9);
        EXPECT_LE(v[2], std::min(320.0, a.bbox_full[2]) + 1e-9);
        EXPECT_LE(v[3], std::min(240.0, a.bbox_full[3]) + 1e-9);
        EXPECT_GT(*a.visible_fraction, 0.0);
        EXPECT_LE(*a.visible_fraction, 1.0);
        const SubjectAnnotation* s = f.find_subject(a.id);
        const size_t person = static_cast<size_t>(s - f.subjects.data());
        for (int j = 0; j < kNumCocoJoints; ++j) {
          const Keypoint& kp = a.keypoints[j];
          if (kp.vis != kVisible) continue;
          ++visible_keypoints;
          const int px = static_cast<int>(kp.u), py = static_cast<int>(kp.v);
          bool own = false;
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              const int x = px + dx, y = py + dy;
              if (x >= 0 && y >= 0 && x < 320 && y < 240 && ids[y * 320 + x] == a.id) own = true;
            }
          on_own_pixel += own;
          if (ids[py * 320 + px] == a.id) {
            // Depth of the surface in front of the joint: the joint's range minus at
            // most the body's local radius there (what a visible joint allows).
            const double range = (s->joints_world[j] - cam->position).norm();
            const double skin = built.people[person].posed.joint_local_radius_m[j];
            const double d = depth[py * 320 + px];
            ++depth_checked;
            if (d <= range + 0.05 && d >= range - skin - 0.05) ++depth_close;
            depth_errors.push_back(range - d);  // how far in front of the joint
          }
        }
      }
      // Sky is +inf depth and id 0.
      for (size_t i = 0; i < depth.size(); ++i)
        if (std::isinf(depth[i])) {
          EXPECT_EQ(ids[i], 0);
        }
    }
  }
  ASSERT_GT(visible_keypoints, 100);
  const double own_share = double(on_own_pixel) / visible_keypoints;
  const double depth_share = double(depth_close) / std::max(1, depth_checked);
  std::nth_element(depth_errors.begin(), depth_errors.begin() + depth_errors.size() / 2,
                   depth_errors.end());
  const double median_error = depth_errors[depth_errors.size() / 2];
  std::printf(
      "[info] %d visible keypoints: %.1f%% on their subject's id pixel (+-1 px); depth at the "
      "joint's pixel within [range - local radius - 5 cm, range + 5 cm] for %.1f%% of %d, "
      "median range - depth %.3f m\n",
      visible_keypoints, 100 * own_share, 100 * depth_share, depth_checked, median_error);
  EXPECT_GT(own_share, 0.95);
  // At 320x240 a pixel spans ~2.5 cm at 10 m, so some joint pixels see a limb or the
  // torso behind the joint; at full resolution the share rises.
  EXPECT_GT(depth_share, 0.85);
  // A visible joint's own skin typically lies a few centimetres in front of it.
  EXPECT_GT(median_error, 0.0);
  EXPECT_LT(median_error, 0.10);
}

TEST(RenderedDataset, ImagesAreIdenticalForOneAndTwoThreads) {
  const fs::path a = generate_into("threads1", 1), b = generate_into("threads2", 2);
  const DatasetManifest ma = read_dataset_manifest(a), mb = read_dataset_manifest(b);
  ASSERT_EQ(ma.frames.size(), mb.frames.size());
  for (size_t i = 0; i < ma.frames.size(); ++i)
    for (const auto& [path, sha] : ma.frames[i].files_sha256)
      EXPECT_EQ(sha, mb.frames[i].files_sha256.at(path))
          << path << " differs between 1 and 2 threads";
  EXPECT_TRUE(read_file_bytes(a / "dataset.json") == read_file_bytes(b / "dataset.json"));
}

}  // namespace
}  // namespace csrd
