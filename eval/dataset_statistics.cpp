#include "eval/dataset_statistics.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/geometry.h"
#include "eval/metrics_report.h"

namespace csrd {

namespace {

double nan() { return std::nan(""); }

double box_height(const Box& b) { return b[3] - b[1]; }

double share(size_t part, size_t whole) {
  return whole ? static_cast<double>(part) / static_cast<double>(whole) : nan();
}

Json to_json(const Distribution& d) {
  auto num = [](double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); };
  return {{"count", d.count},  {"mean", num(d.mean)},     {"min", num(d.min)},
          {"p10", num(d.p10)}, {"median", num(d.median)}, {"p90", num(d.p90)},
          {"max", num(d.max)}};
}

std::vector<std::string> distribution_cells(const std::string& name, const Distribution& d,
                                            int decimals) {
  return {name,
          std::to_string(d.count),
          format_value(d.mean, decimals),
          format_value(d.min, decimals),
          format_value(d.p10, decimals),
          format_value(d.median, decimals),
          format_value(d.p90, decimals),
          format_value(d.max, decimals)};
}

const std::vector<std::string> kDistributionHeaders = {"quantity", "n",      "mean", "min",
                                                       "p10",      "median", "p90",  "max"};

// Rows of the side-by-side table: quantity, paper, this dataset.
std::vector<std::vector<std::string>> comparison_rows(const DatasetStatistics& s) {
  const auto paper = paper_dataset_statistics(s.preset);
  auto p = [&](auto field) { return paper ? field(*paper) : std::string("-"); };
  const double per_image = s.annotations_per_image.mean;
  std::vector<std::vector<std::string>> rows;
  rows.push_back({"frames", p([](const auto& x) {
                    return std::to_string(x.frames) + " (" + std::to_string(x.train_frames) +
                           " train, " + std::to_string(x.test_frames) + " test)";
                  }),
                  std::to_string(s.frames) + (s.split == "all" ? "" : " (" + s.split + ")")});
  rows.push_back(
      {"views", p([](const auto& x) { return std::to_string(x.views); }), std::to_string(s.views)});
  rows.push_back(
      {"images (table's # Images)", p([](const auto& x) { return std::to_string(x.images); }),
       std::to_string(s.fpv_images) + " first-person + " + std::to_string(s.top_images) + " top"});
  rows.push_back({"annotations", p([](const auto& x) { return std::to_string(x.annotations); }),
                  std::to_string(s.annotations)});
  rows.push_back(
      {"annotations per first-person image", p([](const auto& x) {
         // Over the frames x views the text gives; over the table's image count.
         const double by_views = static_cast<double>(x.annotations) / (x.frames * x.views);
         const double by_table = static_cast<double>(x.annotations) / x.images;
         return format_value(by_views, 1) + " (" + format_value(by_table, 1) + " over # Images)";
       }),
       format_value(per_image, 1)});
  rows.push_back({"subjects per frame", p([](const auto& x) {
                    return std::to_string(x.subjects_min) + "-" + std::to_string(x.subjects_max) +
                           " (text: " + std::to_string(x.text_subjects_min) + "-" +
                           std::to_string(x.text_subjects_max) + ")";
                  }),
                  format_value(s.subjects_per_frame.min, 0) + "-" +
                      format_value(s.subjects_per_frame.max, 0) + " (mean " +
                      format_value(s.subjects_per_frame.mean, 1) + ")"});
  return rows;
}

}  // namespace

Distribution distribution_of(std::vector<double> v) {
  Distribution d;
  d.count = v.size();
  if (v.empty()) {
    d.mean = d.min = d.p10 = d.median = d.p90 = d.max = nan();
    return d;
  }
  std::sort(v.begin(), v.end());
  double sum = 0;
  for (double x : v) sum += x;
  d.mean = sum / static_cast<double>(v.size());
  // Nearest rank: the smallest value with at least q of the sample at or below it.
  auto q = [&](double p) {
    const size_t rank = static_cast<size_t>(std::ceil(p * static_cast<double>(v.size())));
    return v[std::clamp<size_t>(rank, 1, v.size()) - 1];
  };
  d.min = v.front();
  d.p10 = q(0.1);
  d.median = q(0.5);
  d.p90 = q(0.9);
  d.max = v.back();
  return d;
}

DatasetStatistics compute_dataset_statistics(const DatasetManifest& manifest,
                                             const std::vector<FrameAnnotation>& frames,
                                             const Split& split) {
  DatasetStatistics s;
  s.dataset_id = manifest.dataset_id;
  s.preset = manifest.preset;
  s.split = split.name();
  s.frames = static_cast<int>(frames.size());
  for (const FrameAnnotation& f : frames)
    s.views = std::max(s.views, static_cast<int>(f.views.size()));

  std::vector<double> per_image, subjects, walkers, wearers, shared, heights, fractions, distances,
      baselines, angles;
  std::map<std::string, std::vector<double>> shared_by_pair;
  std::vector<size_t> seen_count(static_cast<size_t>(s.views) + 1, 0);
  size_t subjects_total = 0, pairs_at_most_4 = 0, buckets[4] = {0, 0, 0, 0};
  for (const FrameAnnotation& f : frames) {
    s.fpv_images += manifest.has_images ? static_cast<int>(f.views.size()) : 0;
    s.top_images += manifest.has_images ? 1 : 0;
    subjects.push_back(static_cast<double>(f.subjects.size()));
    size_t n_wearers = 0;
    for (const auto& sub : f.subjects) n_wearers += sub.is_camera_wearer;
    wearers.push_back(static_cast<double>(n_wearers));
    walkers.push_back(static_cast<double>(f.subjects.size() - n_wearers));

    std::vector<std::set<int>> seen(f.views.size());
    for (size_t k = 0; k < f.views.size(); ++k) {
      const ViewAnnotation& v = f.views[k];
      const CameraAnnotation* cam = f.find_camera(v.view);
      CSRD_CHECK(cam != nullptr, "a view without its camera");
      per_image.push_back(static_cast<double>(v.annotations.size()));
      s.annotations += static_cast<int>(v.annotations.size());
      for (const ViewSubjectAnnotation& a : v.annotations) {
        seen[k].insert(a.id);
        const double h = box_height(a.bbox_visible ? *a.bbox_visible : a.bbox_full);
        heights.push_back(h);
        ++buckets[h < 50 ? 0 : h < 100 ? 1 : h < 200 ? 2 : 3];
        if (a.visible_fraction) fractions.push_back(*a.visible_fraction);
        if (const SubjectAnnotation* sub = f.find_subject(a.id))
          distances.push_back((sub->position - cam->position.head<2>()).norm());
      }
    }
    for (const auto& sub : f.subjects) {
      size_t k = 0;
      for (const auto& view_set : seen) k += view_set.count(sub.id);
      ++seen_count[std::min(k, seen_count.size() - 1)];
      ++subjects_total;
    }
    for (size_t i = 0; i < f.views.size(); ++i)
      for (size_t j = i + 1; j < f.views.size(); ++j) {
        size_t both = 0;
        for (int id : seen[i]) both += seen[j].count(id);
        shared.push_back(static_cast<double>(both));
        pairs_at_most_4 += both <= 4;
        shared_by_pair[std::to_string(f.views[i].view) + "-" + std::to_string(f.views[j].view)]
            .push_back(static_cast<double>(both));
      }
    for (size_t i = 0; i < f.cameras.size(); ++i)
      for (size_t j = i + 1; j < f.cameras.size(); ++j) {
        const CameraAnnotation &a = f.cameras[i], &b = f.cameras[j];
        baselines.push_back((a.position.head<2>() - b.position.head<2>()).norm());
        angles.push_back(std::abs(angle_diff_deg(a.yaw_deg, b.yaw_deg)));
      }
  }
  s.annotations_per_image = distribution_of(per_image);
  s.subjects_per_frame = distribution_of(subjects);
  s.walkers_per_frame = distribution_of(walkers);
  s.wearers_per_frame = distribution_of(wearers);
  for (size_t k = 0; k < seen_count.size(); ++k)
    s.seen_in_k_views.push_back(share(seen_count[k], subjects_total));
  s.shared_per_pair = distribution_of(shared);
  for (auto& [pair, values] : shared_by_pair) s.shared_by_pair[pair] = distribution_of(values);
  s.share_of_pairs_with_at_most_4_shared = share(pairs_at_most_4, shared.size());
  s.visible_height_px = distribution_of(heights);
  for (int b = 0; b < 4; ++b) s.height_buckets[b] = share(buckets[b], heights.size());
  s.visible_fraction = distribution_of(fractions);
  s.distance_m = distribution_of(distances);
  s.camera_baseline_m = distribution_of(baselines);
  s.camera_angle_deg = distribution_of(angles);
  return s;
}

std::vector<FrameAnnotation> read_split_frames(const std::filesystem::path& dataset_dir,
                                               const DatasetManifest& manifest,
                                               const Split& split) {
  std::vector<FrameAnnotation> frames;
  for (const ManifestFrame& f : manifest.frames)
    if (split.contains(f.split))
      frames.push_back(read_frame_annotation(frame_annotation_path(dataset_dir, f.frame)));
  if (frames.empty())
    throw InputError((dataset_dir / "dataset.json").string(), "frames",
                     "no frame of split " + split.name());
  return frames;
}

DatasetStatistics dataset_statistics(const std::filesystem::path& dataset_dir, const Split& split) {
  const DatasetManifest manifest = read_dataset_manifest(dataset_dir);
  return compute_dataset_statistics(manifest, read_split_frames(dataset_dir, manifest, split),
                                    split);
}

std::optional<PaperDatasetStatistics> paper_dataset_statistics(const std::string& preset) {
  // Supplementary table "Dataset statistics" (# Images, # Annotations, # Views, # Sub./Frm.)
  // and the main text: 2,000 pairs (1,000 train, 1,000 test) for CSRD-II, 1,000 groups of
  // five images (test only) for CSRD-V, "from 10 to 25" subjects, 5-20 walking and 5
  // camera wearers. Variants (csrd5-sparse, csrd5-hard) are compared with the set they vary.
  auto family = [&](const std::string& base) {
    return preset == base || preset.rfind(base + "-", 0) == 0;
  };
  if (family("csrd2"))
    return PaperDatasetStatistics{"CSRD-II", 2000, 1000, 1000, 2, 3000, 51000, 5, 25, 10, 25};
  if (family("csrd5"))
    return PaperDatasetStatistics{"CSRD-V", 1000, 0, 1000, 5, 5000, 97000, 5, 25, 10, 25};
  return std::nullopt;
}

Json to_json(const DatasetStatistics& s) {
  Json j;
  j["format"] = "csrd-dataset-statistics 1";
  j["dataset_id"] = s.dataset_id;
  j["preset"] = s.preset;
  j["split"] = s.split;
  j["frames"] = s.frames;
  j["views"] = s.views;
  j["images"] = {{"first_person", s.fpv_images}, {"top", s.top_images}};
  j["annotations"] = s.annotations;
  j["annotations_per_image"] = to_json(s.annotations_per_image);
  j["subjects_per_frame"] = to_json(s.subjects_per_frame);
  j["walkers_per_frame"] = to_json(s.walkers_per_frame);
  j["wearers_per_frame"] = to_json(s.wearers_per_frame);
  Json seen = Json::array();
  for (double x : s.seen_in_k_views) seen.push_back(std::isfinite(x) ? Json(x) : Json(nullptr));
  j["share_seen_in_k_views"] = seen;
  j["shared_per_pair"] = to_json(s.shared_per_pair);
  Json by_pair = Json::object();
  for (const auto& [pair, d] : s.shared_by_pair) by_pair[pair] = to_json(d);
  j["shared_by_pair"] = by_pair;
  j["share_of_pairs_with_at_most_4_shared"] = s.share_of_pairs_with_at_most_4_shared;
  j["visible_height_px"] = to_json(s.visible_height_px);
  j["height_buckets"] = {{"<50", s.height_buckets[0]},
                         {"50-100", s.height_buckets[1]},
                         {"100-200", s.height_buckets[2]},
                         {">=200", s.height_buckets[3]}};
  j["visible_fraction"] = to_json(s.visible_fraction);
  j["distance_m"] = to_json(s.distance_m);
  j["camera_baseline_m"] = to_json(s.camera_baseline_m);
  j["camera_angle_deg"] = to_json(s.camera_angle_deg);
  if (const auto p = paper_dataset_statistics(s.preset))
    j["paper"] = {{"name", p->name},
                  {"frames", p->frames},
                  {"train_frames", p->train_frames},
                  {"test_frames", p->test_frames},
                  {"views", p->views},
                  {"images", p->images},
                  {"annotations", p->annotations},
                  {"subjects_per_frame", {p->subjects_min, p->subjects_max}},
                  {"subjects_per_frame_text", {p->text_subjects_min, p->text_subjects_max}}};
  return j;
}

namespace {

std::vector<std::vector<std::string>> distribution_rows(const DatasetStatistics& s) {
  std::vector<std::vector<std::string>> rows = {
      distribution_cells("annotations per first-person image", s.annotations_per_image, 1),
      distribution_cells("subjects per frame", s.subjects_per_frame, 1),
      distribution_cells("walkers per frame", s.walkers_per_frame, 1),
      distribution_cells("camera wearers per frame", s.wearers_per_frame, 1),
      distribution_cells("people both views of a pair annotate", s.shared_per_pair, 1)};
  for (const auto& [pair, d] : s.shared_by_pair)
    rows.push_back(distribution_cells("  views " + pair, d, 1));
  rows.push_back(distribution_cells("visible-box height (px)", s.visible_height_px, 0));
  rows.push_back(distribution_cells("visible fraction", s.visible_fraction, 2));
  rows.push_back(distribution_cells("distance camera-person (m)", s.distance_m, 1));
  rows.push_back(distribution_cells("camera baseline (m)", s.camera_baseline_m, 1));
  rows.push_back(distribution_cells("camera yaw difference (deg)", s.camera_angle_deg, 0));
  return rows;
}

std::vector<std::vector<std::string>> share_rows(const DatasetStatistics& s) {
  std::vector<std::vector<std::string>> rows;
  for (size_t k = 0; k < s.seen_in_k_views.size(); ++k)
    rows.push_back(
        {"subjects seen in " + std::to_string(k) + " of " + std::to_string(s.views) + " views",
         format_value(100.0 * s.seen_in_k_views[k], 1)});
  rows.push_back({"view pairs sharing <= 4 people",
                  format_value(100.0 * s.share_of_pairs_with_at_most_4_shared, 1)});
  const char* names[4] = {"< 50 px", "50-100 px", "100-200 px", ">= 200 px"};
  for (int b = 0; b < 4; ++b)
    rows.push_back({std::string("annotations with visible height ") + names[b],
                    format_value(100.0 * s.height_buckets[b], 1)});
  return rows;
}

std::string html_table(const std::vector<std::string>& headers,
                       const std::vector<std::vector<std::string>>& rows) {
  auto esc = [](const std::string& t) {
    std::string o;
    for (char c : t)
      o += c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '&' ? "&amp;" : std::string(1, c);
    return o;
  };
  std::ostringstream out;
  out << "<table><tr>";
  for (const auto& h : headers) out << "<th>" << esc(h) << "</th>";
  out << "</tr>\n";
  for (const auto& r : rows) {
    out << "<tr>";
    for (size_t i = 0; i < r.size(); ++i)
      out << (i ? "<td class=\"num\">" : "<td>") << esc(r[i]) << "</td>";
    out << "</tr>\n";
  }
  out << "</table>\n";
  return out.str();
}

std::string paper_header(const DatasetStatistics& s) {
  const auto p = paper_dataset_statistics(s.preset);
  return p ? "paper (" + p->name + ")" : std::string("paper");
}

}  // namespace

std::string statistics_text(const DatasetStatistics& s) {
  std::ostringstream out;
  out << "dataset " << s.dataset_id << " (preset " << s.preset << ", split " << s.split << ")\n"
      << format_text_table({"", paper_header(s), "this dataset"}, comparison_rows(s)) << "\n"
      << format_text_table(kDistributionHeaders, distribution_rows(s)) << "\n"
      << format_text_table({"share", "%"}, share_rows(s));
  return out.str();
}

std::string statistics_html(const DatasetStatistics& s) {
  return html_table({"", paper_header(s), "this dataset"}, comparison_rows(s)) +
         html_table(kDistributionHeaders, distribution_rows(s)) +
         html_table({"share", "%"}, share_rows(s));
}

}  // namespace csrd
