#include "pipeline/reid_crops.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include <tbb/parallel_for.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/annotation.h"
#include "core/dataset_manifest.h"
#include "core/error.h"
#include "core/geometry.h"
#include "core/json_io.h"
#include "core/person_view_context.h"

namespace csrd {

BgrImage reid_crop(const BgrImage& image, const Detection& d) {
  CSRD_CHECK(!image.empty(), "reid_crop needs an image");
  const double cx = 0.5 * (d.bbox[0] + d.bbox[2]), cy = 0.5 * (d.bbox[1] + d.bbox[3]);
  double h = std::max(d.bbox[3] - d.bbox[1], 1.0), w = std::max(d.bbox[2] - d.bbox[0], 1.0);
  const double aspect = static_cast<double>(kReidCropHeight) / kReidCropWidth;
  if (h > aspect * w)
    w = h / aspect;
  else
    h = aspect * w;
  // Integer region (at least one pixel), filled grey where it leaves the image.
  const int x0 = static_cast<int>(std::floor(cx - 0.5 * w));
  const int y0 = static_cast<int>(std::floor(cy - 0.5 * h));
  const int rw = std::max(1, static_cast<int>(std::lround(w)));
  const int rh = std::max(1, static_cast<int>(std::lround(h)));
  const cv::Mat src(image.height, image.width, CV_8UC3,
                    const_cast<unsigned char*>(image.bgr.data()));
  const cv::Rect wanted(x0, y0, rw, rh);
  const cv::Rect inside = wanted & cv::Rect(0, 0, image.width, image.height);
  // A region inside the image is resampled where it lies (cv::resize reads no pixel outside
  // the view it is given, so the bytes are those of a copy); one that leaves it is copied
  // onto grey first.
  cv::Mat region;
  if (inside == wanted) {
    region = src(inside);
  } else {
    region = cv::Mat(rh, rw, CV_8UC3, cv::Scalar(128, 128, 128));
    if (inside.area() > 0) src(inside).copyTo(region(inside - cv::Point(x0, y0)));
  }
  cv::Mat out;
  const bool shrink = rh > kReidCropHeight;
  cv::resize(region, out, cv::Size(kReidCropWidth, kReidCropHeight), 0, 0,
             shrink ? cv::INTER_AREA : cv::INTER_LINEAR);
  BgrImage crop;
  crop.width = kReidCropWidth;
  crop.height = kReidCropHeight;
  crop.bgr.assign(out.data, out.data + out.total() * 3);
  return crop;
}

ReidCropSummary write_reid_crops(const ReidCropRequest& r) {
  const DatasetManifest manifest = read_dataset_manifest(r.dataset);
  if (!manifest.has_images)
    throw InputError((r.dataset / "dataset.json").string(), "has_images",
                     "the dataset has no images to crop");
  const DetectionSet detections = read_detections(r.detections);
  const DetectionIdSet ids = read_detection_ids(default_detection_ids_path(r.detections));
  if (std::filesystem::exists(r.out) && !std::filesystem::is_empty(r.out))
    throw InputError(r.out.string(), "", "output folder exists and is not empty");
  std::filesystem::create_directories(r.out / "crops");

  struct Job {
    int frame, view;
    const ViewDetections* detections;
    std::filesystem::path image;
    std::vector<int> identities;     // per detection; -1 = skipped (false or too small)
    std::vector<double> facing_deg;  // per detection (core/person_view_context.h)
  };
  std::vector<Job> jobs;
  ReidCropSummary summary;
  for (const ManifestFrame& mf : manifest.frames) {
    if (!r.split.contains(mf.split)) continue;
    const FrameDetections* fd = detections.find_frame(mf.frame);
    if (!fd) continue;
    const FrameDetectionIds* fid = ids.find_frame(mf.frame);
    const std::string where = "frame " + std::to_string(mf.frame);
    if (!fid)
      throw InputError(default_detection_ids_path(r.detections).string(), where, "frame missing");
    const FrameAnnotation ann = read_frame_annotation(frame_annotation_path(r.dataset, mf.frame));
    ++summary.frames;
    for (const ViewDetections& vd : fd->views) {
      Job job{mf.frame, vd.view, &vd, {}, {}, {}};
      const CameraAnnotation* camera = ann.find_camera(vd.view);
      if (!camera)
        throw InputError(frame_annotation_path(r.dataset, mf.frame).string(), "cameras",
                         "no camera for view " + std::to_string(vd.view));
      const std::string prefix =
          "images/view" + std::to_string(vd.view) + "/" + frame_stem(mf.frame) + ".";
      for (const auto& [rel, sha] : mf.files_sha256)
        if (rel.rfind(prefix, 0) == 0) job.image = r.dataset / rel;
      if (job.image.empty())
        throw InputError((r.dataset / "dataset.json").string(), where,
                         "no image for view " + std::to_string(vd.view));
      for (size_t i = 0; i < vd.detections.size(); ++i) {
        const Detection& d = vd.detections[i];
        const int id = fid->id_of(vd.view, static_cast<int>(i));
        const SubjectAnnotation* s = id ? ann.find_subject(id) : nullptr;
        if (!s) {
          ++summary.skipped_false;
          job.identities.push_back(-1);
        } else if (d.bbox[3] - d.bbox[1] < r.min_height_px) {
          ++summary.skipped_small;
          job.identities.push_back(-1);
        } else {
          job.identities.push_back(s->identity);
        }
        job.facing_deg.push_back(s ? facing_deg(*s, *camera) : 0.0);
      }
      jobs.push_back(std::move(job));
    }
  }
  auto crop_name = [](int identity, int view, int frame, size_t index) {
    char name[64];
    std::snprintf(name, sizeof name, "%04d_c%d_f%06d_d%02zu.png", identity, view, frame, index);
    return std::string(name);
  };
  tbb::parallel_for(size_t{0}, jobs.size(), [&](size_t k) {
    const Job& job = jobs[k];
    const BgrImage image = read_bgr_image(job.image);
    for (size_t i = 0; i < job.identities.size(); ++i) {
      if (job.identities[i] < 0) continue;
      write_bgr_image(r.out / "crops" / crop_name(job.identities[i], job.view, job.frame, i),
                      reid_crop(image, job.detections->detections[i]));
    }
  });
  Json list = Json::array();
  std::set<int> identities;
  for (const Job& job : jobs) {
    ++summary.images;
    for (size_t i = 0; i < job.identities.size(); ++i) {
      if (job.identities[i] < 0) continue;
      list.push_back({{"file", "crops/" + crop_name(job.identities[i], job.view, job.frame, i)},
                      {"identity", job.identities[i]},
                      {"frame", job.frame},
                      {"view", job.view},
                      {"detection", i},
                      {"facing_deg", round_to(job.facing_deg[i], 1e-3)}});
      identities.insert(job.identities[i]);
      ++summary.crops;
    }
  }
  summary.identities = static_cast<int>(identities.size());
  Json j;
  j["format"] = "csrd-reid-crops 1";
  j["dataset"] = manifest.dataset_id;
  j["detections"] = r.detections.filename().string();
  j["split"] = r.split.name();
  j["crop_size"] = {{"width", kReidCropWidth}, {"height", kReidCropHeight}};
  j["min_height_px"] = r.min_height_px;
  j["crops"] = std::move(list);
  write_json_atomic(r.out / "crops.json", j);
  return summary;
}

}  // namespace csrd
