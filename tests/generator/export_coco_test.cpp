// COCO keypoints export: schema, and keypoints/boxes equal to the canonical annotations.
#include <gtest/gtest.h>
#include <unistd.h>

#include <map>
#include <set>

#include "core/coco.h"
#include "core/dataset_files.h"
#include "core/json_io.h"
#include "generator/detector_model.h"
#include "generator/export_coco.h"
#include "generator/image_io.h"
#include "tests/generator/small_dataset.h"

namespace csrd {
namespace {

namespace fs = std::filesystem;

using csrd::testing::small_dataset;
fs::path fresh_dir(const std::string& name) {
  return csrd::testing::fresh_dir("export_coco", name);
}

TEST(ExportCoco, SchemaAndKeypointsEqualTheCanonicalOnes) {
  const fs::path root = small_dataset();
  const fs::path out = fresh_dir("schema");
  ExportOptions options;
  options.out = out;
  const ExportSummary s = export_coco(root, options);
  const DatasetManifest manifest = read_dataset_manifest(root);
  const auto frames = read_dataset_frames(root, manifest, Split::all());
  EXPECT_EQ(s.files, manifest.num_views + 1);  // one split (test)
  const Json all = read_json_file(out / "annotations" / "person_keypoints_test.json");
  for (const char* key : {"info", "licenses", "images", "annotations", "categories"})
    ASSERT_TRUE(all.contains(key)) << key;
  ASSERT_EQ(all["categories"].size(), 1u);
  const Json& cat = all["categories"][0];
  EXPECT_EQ(cat["id"], 1);
  EXPECT_EQ(cat["name"], "person");
  ASSERT_EQ(cat["keypoints"].size(), 17u);
  for (int j = 0; j < kNumCocoJoints; ++j)
    EXPECT_EQ(cat["keypoints"][j].get<std::string>(), std::string(coco_joint_names()[j]));
  EXPECT_EQ(cat["keypoints"][0], "nose");
  EXPECT_EQ(cat["keypoints"][16], "right_ankle");
  ASSERT_EQ(cat["skeleton"].size(), 19u);
  for (const auto& e : cat["skeleton"]) {
    EXPECT_GE(e[0].get<int>(), 1);
    EXPECT_LE(e[1].get<int>(), 17);
  }
  EXPECT_EQ(cat["skeleton"][0],
            Json::array({16, 14}));  // COCO's first edge: left ankle - left knee

  std::set<int64_t> image_ids, ann_ids;
  std::map<int64_t, Json> images;
  for (const auto& im : all["images"]) {
    EXPECT_TRUE(image_ids.insert(im["id"].get<int64_t>()).second);
    for (const char* key : {"file_name", "width", "height"}) EXPECT_TRUE(im.contains(key)) << key;
    images[im["id"].get<int64_t>()] = im;
  }
  size_t expected_images = 0, expected_annotations = 0;
  std::map<int64_t, const ViewSubjectAnnotation*> truth;
  std::map<int64_t, const FrameAnnotation*> truth_frame;
  for (const auto& f : frames)
    for (const auto& v : f.views) {
      ++expected_images;
      for (const auto& a : v.annotations) {
        Box b;
        if (!detector_visible_box(a, f.find_camera(v.view)->camera, b)) continue;
        ++expected_annotations;
        truth[(int64_t(f.frame) * 100 + v.view) * 1000 + a.id] = &a;
        truth_frame[(int64_t(f.frame) * 100 + v.view) * 1000 + a.id] = &f;
      }
    }
  EXPECT_EQ(all["images"].size(), expected_images);
  ASSERT_EQ(all["annotations"].size(), expected_annotations);
  for (const auto& an : all["annotations"]) {
    const int64_t id = an["id"].get<int64_t>();
    EXPECT_TRUE(ann_ids.insert(id).second);
    ASSERT_TRUE(truth.count(id));
    const ViewSubjectAnnotation& a = *truth[id];
    EXPECT_TRUE(image_ids.count(an["image_id"].get<int64_t>()));
    EXPECT_EQ(an["category_id"], 1);
    EXPECT_EQ(an["iscrowd"], 0);
    EXPECT_EQ(an["track_id"].get<int>(), a.id);
    EXPECT_EQ(an["identity"].get<int>(), truth_frame[id]->find_subject(a.id)->identity);
    const Json& k = an["keypoints"];
    ASSERT_EQ(k.size(), 51u);
    int n = 0;
    for (int j = 0; j < kNumCocoJoints; ++j) {
      const Keypoint& t = a.keypoints[j];
      EXPECT_EQ(k[3 * j + 2].get<int>(), t.vis);
      if (t.vis == kOutsideImage) {
        EXPECT_EQ(k[3 * j].get<double>(), 0.0);
        EXPECT_EQ(k[3 * j + 1].get<double>(), 0.0);
      } else {
        ++n;
        EXPECT_DOUBLE_EQ(k[3 * j].get<double>(), t.u);
        EXPECT_DOUBLE_EQ(k[3 * j + 1].get<double>(), t.v);
      }
    }
    EXPECT_EQ(an["num_keypoints"].get<int>(), n);
    const Json& b = an["bbox"];
    ASSERT_EQ(b.size(), 4u);
    EXPECT_GT(b[2].get<double>(), 0.0);
    EXPECT_GT(b[3].get<double>(), 0.0);
    EXPECT_NEAR(an["area"].get<double>(), b[2].get<double>() * b[3].get<double>(), 1e-9);
    const Json& im = images[an["image_id"].get<int64_t>()];
    EXPECT_GE(b[0].get<double>(), 0.0);
    EXPECT_LE(b[0].get<double>() + b[2].get<double>(), im["width"].get<double>() + 1e-9);
  }
  // The per-view files partition the all-views file.
  size_t per_view_annotations = 0;
  for (int k = 1; k <= manifest.num_views; ++k) {
    const Json v = read_json_file(out / "annotations" /
                                  ("person_keypoints_test_view" + std::to_string(k) + ".json"));
    for (const auto& an : v["annotations"]) {
      EXPECT_TRUE(ann_ids.count(an["id"].get<int64_t>()));
      EXPECT_EQ(an["image_id"].get<int64_t>() % 100, k);
    }
    per_view_annotations += v["annotations"].size();
  }
  EXPECT_EQ(per_view_annotations, all["annotations"].size());
}

// An RLE decoder written from COCO's description (pycocotools maskApi.c, rleFrString),
// independent of core/coco_rle.cpp: string -> counts -> column-major mask.
std::vector<uint8_t> decode_coco_rle(const std::string& s, int h, int w) {
  std::vector<long> counts;
  for (size_t p = 0; p < s.size();) {
    long x = 0;
    int k = 0, more = 1;
    while (more) {
      const long c = long(s[p]) - 48;
      x |= (c & 0x1f) << 5 * k;
      more = c & 0x20;
      p++, k++;
      // Sign-extend the 5k-bit value (COCO's `x |= -1 << 5 * k`, without shifting a
      // negative number).
      if (!more && (c & 0x10)) x -= 1L << 5 * k;
    }
    if (counts.size() > 2) x += counts[counts.size() - 2];
    counts.push_back(x);
  }
  std::vector<uint8_t> mask;  // column-major
  uint8_t value = 0;
  for (long n : counts) {
    mask.insert(mask.end(), size_t(n), value);
    value ^= 1;
  }
  EXPECT_EQ(mask.size(), size_t(h) * size_t(w));
  mask.resize(size_t(h) * size_t(w));
  return mask;
}

TEST(ExportCoco, SegmentationIsTheIdBufferAndAreaItsPixels) {
  ConfigRequest r;
  r.preset = "csrd5";
  r.frames = 2;
  r.set = {"image.width=320", "image.height=240", "image.samples_per_pixel=1"};
  GenerateOptions o;
  o.images = true;
  const fs::path root =
      csrd::testing::generated_once(resolve_config(r), o, "csrd_export_coco_masks_");
  const fs::path out = fresh_dir("masks");
  ExportOptions options;
  options.out = out;
  export_coco(root, options);
  const Json all = read_json_file(out / "annotations" / "person_keypoints_test.json");
  std::map<int64_t, std::vector<uint16_t>> ids_by_image;
  for (const auto& im : all["images"]) {
    std::vector<uint16_t> ids;
    const ImageSize size =
        read_ids_png(root / "ids" / ("view" + std::to_string(im["view"].get<int>())) /
                         (frame_stem(im["frame"].get<int>()) + ".png"),
                     ids);
    ASSERT_EQ(size.width, 320);
    ids_by_image[im["id"].get<int64_t>()] = ids;
  }
  int checked = 0;
  for (const auto& an : all["annotations"]) {
    ASSERT_TRUE(an.contains("segmentation"));
    const Json& seg = an["segmentation"];
    ASSERT_EQ(seg["size"], Json::array({240, 320}));
    const std::vector<uint8_t> mask = decode_coco_rle(seg["counts"].get<std::string>(), 240, 320);
    const auto& ids = ids_by_image.at(an["image_id"].get<int64_t>());
    const int id = an["subject_id"].get<int>();
    int pixels = 0, wrong = 0;
    for (int x = 0; x < 320; ++x)
      for (int y = 0; y < 240; ++y) {
        const bool in_mask = mask[size_t(x) * 240 + size_t(y)] != 0;
        const bool in_ids = ids[size_t(y) * 320 + size_t(x)] == id;
        pixels += in_mask;
        wrong += in_mask != in_ids;
      }
    EXPECT_EQ(wrong, 0) << "annotation " << an["id"];
    EXPECT_EQ(an["area"].get<int>(), pixels);
    EXPECT_GT(pixels, 0);
    // The mask lies in the box.
    const Json& b = an["bbox"];
    EXPECT_LE(pixels, b[2].get<double>() * b[3].get<double>() + 1e-9);
    ++checked;
  }
  EXPECT_GT(checked, 20);
}

}  // namespace
}  // namespace csrd
