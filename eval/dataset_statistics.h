// Statistics of a dataset's annotations, the quantities the paper's "Dataset statistics"
// table and text give (images, annotations, views, subjects per frame) and the ones that
// decide how hard registration is: how many people the views share, how large and how
// visible they are, how far the cameras stand apart. `csrd stats` prints them beside the
// paper's numbers for the preset the dataset mimics.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/annotation.h"
#include "core/dataset_manifest.h"
#include "core/split.h"
#include "core/json_io.h"

namespace csrd {

// Quantiles of a sample (nearest rank); all NaN when the sample is empty.
struct Distribution {
  size_t count = 0;
  double mean = 0, min = 0, p10 = 0, median = 0, p90 = 0, max = 0;
};
Distribution distribution_of(std::vector<double> values);

struct DatasetStatistics {
  std::string dataset_id, preset, split;  // split: "all" or the split counted
  int frames = 0;
  int views = 0;                       // first-person views per frame (the most any frame has)
  int fpv_images = 0, top_images = 0;  // images the dataset holds (0 without images)
  int annotations = 0;                 // people annotated in first-person views
  Distribution annotations_per_image;  // per first-person view
  Distribution subjects_per_frame, walkers_per_frame, wearers_per_frame;
  // Share of the frame's subjects seen in exactly k first-person views, k = 0..views.
  std::vector<double> seen_in_k_views;
  // People both views of a pair annotate, over frames and view pairs; and per pair.
  Distribution shared_per_pair;
  std::map<std::string, Distribution> shared_by_pair;  // "1-2" -> ...
  double share_of_pairs_with_at_most_4_shared = 0;     // what two-view registration needs
  Distribution visible_height_px;  // visible box (full box without images), per annotation
  Distribution visible_fraction;   // per annotation; empty without images
  // Share of annotations by visible-box height: < 50, 50-100, 100-200, >= 200 px.
  std::array<double, 4> height_buckets{};
  Distribution distance_m;         // ground distance from the camera to each annotated person
  Distribution camera_baseline_m;  // ground distance between the two cameras of each pair
  Distribution camera_angle_deg;   // |yaw difference| of each camera pair, in [0, 180]
};

// Every frame given (the caller picks a split).
DatasetStatistics compute_dataset_statistics(const DatasetManifest& manifest,
                                             const std::vector<FrameAnnotation>& frames,
                                             const Split& split = Split::all());

// The frames of `split` of a dataset folder; InputError when the split has no frame.
std::vector<FrameAnnotation> read_split_frames(const std::filesystem::path& dataset_dir,
                                               const DatasetManifest& manifest,
                                               const Split& split);

// Reads the manifest and the frames of `split` of the dataset
// folder and computes their statistics.
DatasetStatistics dataset_statistics(const std::filesystem::path& dataset_dir,
                                     const Split& split = Split::all());

// What the paper reports for its datasets (supplementary "Dataset statistics" table and
// the dataset paragraph of the main text).
struct PaperDatasetStatistics {
  std::string name;  // "CSRD-II", "CSRD-V"
  int frames = 0, train_frames = 0, test_frames = 0, views = 0;
  int images = 0;                                    // the table's "# Images"
  int annotations = 0;                               // the table's "# Annotations"
  int subjects_min = 0, subjects_max = 0;            // the table's "# Sub./Frm."
  int text_subjects_min = 0, text_subjects_max = 0;  // the text: 5-20 walking + 5 wearers
};
// The paper's numbers for the preset a dataset mimics ("csrd2", "csrd5"); none otherwise.
std::optional<PaperDatasetStatistics> paper_dataset_statistics(const std::string& preset);

Json to_json(const DatasetStatistics& stats);
// Text tables: the paper's rows beside this dataset's, then the distributions.
std::string statistics_text(const DatasetStatistics& stats);
// The same as HTML tables (for csrd bench's report).
std::string statistics_html(const DatasetStatistics& stats);

}  // namespace csrd
