#include "generator/exporter.h"

#include "core/error.h"
#include "core/output_paths.h"
#include "generator/export_coco.h"
#include "generator/export_csrd.h"
#include "generator/export_wildtrack.h"

namespace csrd {

namespace fs = std::filesystem;

const std::vector<Exporter>& exporters() {
  static const std::vector<Exporter> list = {
      {"csrd",
       "the BEVSee authors' loaders: hor<k>_video/, top_video/, annotation/camera<k>.txt and "
       "fp, fps, fv, fv_sk_box, f_top_bbox_pid",
       /*uses_detections=*/true, &export_csrd},
      {"coco",
       "COCO person keypoints: annotations/person_keypoints_<split>[_view<k>].json, images/", false,
       &export_coco},
      {"wildtrack",
       "WILDTRACK / MultiviewX (MVDet): annotations_positions/, calibrations/, Image_subsets/",
       false, &export_wildtrack},
  };
  return list;
}

const Exporter& find_exporter(const std::string& name, const std::string& field) {
  std::string known;
  for (const Exporter& e : exporters()) {
    if (e.name == name) return e;
    known += (known.empty() ? "" : ", ") + e.name;
  }
  throw InputError("command line", field, "unknown format '" + name + "' (known: " + known + ")");
}

ExportSummary export_dataset(const std::string& format, const fs::path& dataset,
                             const ExportOptions& options) {
  const Exporter& e = find_exporter(format);
  if (options.detections && !e.uses_detections) {
    std::string users;
    for (const Exporter& x : exporters())
      if (x.uses_detections) users += (users.empty() ? "--format " : ", ") + x.name;
    throw InputError("command line", "--detections", "only " + users + " uses detections");
  }
  return e.run(dataset, options);
}

void prepare_export_dir(const fs::path& dataset, const ExportOptions& options) {
  if (options.out.empty()) throw InputError("command line", "--out", "required");
  check_outputs_avoid_inputs(
      {{options.out, "--out", false, /*replaces_contents=*/true}},
      {{dataset, "--dataset", InputKind::kDataset},
       {options.detections.value_or(fs::path()), "--detections", InputKind::kFile}});
  if (fs::exists(options.out)) {
    if (!fs::is_directory(options.out))
      throw InputError(options.out.string(), "--out", "exists and is not a folder");
    if (!fs::is_empty(options.out) && !options.overwrite)
      throw InputError(options.out.string(), "--out",
                       "folder is not empty (pass --overwrite to replace its files)");
  }
  fs::create_directories(options.out);
}

void link_or_copy_file(const fs::path& from, const fs::path& to, bool link) {
  fs::create_directories(to.parent_path());
  std::error_code ec;
  fs::remove(to, ec);
  if (link) {
    fs::create_hard_link(from, to, ec);
    if (!ec) return;
  }
  fs::copy_file(from, to, fs::copy_options::overwrite_existing);
}

}  // namespace csrd
