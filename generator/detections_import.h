// `csrd detect --from FILE`: ingests a real detector's output (OpenPifPaf-style
// predictions per image, mapped to frame/view) into the detections format of
// docs/detections.md and assigns the sidecar ids by Hungarian matching of boxes at
// IoU >= 0.5 against the annotations' visible boxes. The file format is documented in
// docs/detections.md:
//
//   {"images": [
//      {"frame": 12, "view": 1, "predictions": [
//          {"keypoints": [x, y, c, ... 17 joints], "bbox": [x, y, w, h], "score": 0.8}]},
//      {"frame": 12, "view": 2, "file": "pifpaf/v2/000012.jpg.predictions.json"}]}
//
// where "file" names an OpenPifPaf --json-output file (a list of such predictions),
// relative to FILE's folder.
#pragma once

#include <filesystem>
#include <vector>

#include "core/annotation.h"
#include "core/detections.h"
#include "generator/detector_model.h"

namespace csrd {

double box_iou(const Box& a, const Box& b);

// Subject id of each detection (0 = none): the assignment maximising the summed IoU
// among pairs with IoU >= min_iou, against the detector_visible_box of each annotation.
std::vector<int> match_detection_ids(const std::vector<Detection>& detections,
                                     const ViewAnnotation& view, const PinholeCamera& camera,
                                     double min_iou = 0.5);

// Reads FILE and checks it against the dataset's frames (every (frame, view) must exist
// in `frames`); the result covers each frame named in FILE with all of its views.
// result.people / stats describe the ground truth against the matched detections.
struct ImportResult {
  DetectionSet detections;
  DetectionIdSet ids;
  DetectionStats stats;
  int images = 0;  // images named in FILE
};
ImportResult import_detections(const std::filesystem::path& file,
                               const std::vector<FrameAnnotation>& frames, double min_iou = 0.5);
// The same from FILE's parsed JSON; "file" entries resolve against base_dir.
ImportResult import_detections_json(const Json& json, const std::string& file,
                                    const std::filesystem::path& base_dir,
                                    const std::vector<FrameAnnotation>& frames,
                                    double min_iou = 0.5);

}  // namespace csrd
