// Fits the simulated detector (generator/detector_model.h) to a real detector's output on
// a dataset: the recall model (logistic in visible height, visible fraction, crowding and
// truncation), facing-dependent left/right swaps, per-joint-group offsets and noise with a
// heavy tail, joint drops, duplicates and background false positives. `csrd
// calibrate-detector` writes the result as a calibration file that `--model FILE.json`
// (and, for the shipped one, `--model movenet`) simulates.
//
// Every term is first estimated from the real detections, then the simulation is run on
// the same frames and the recall intercept, swap and duplicate rates are corrected by
// what the simulation shows (the model's other misses, noise that looks like a swap).
#pragma once

#include <string>
#include <vector>

#include "core/annotation.h"
#include "core/detections.h"
#include "core/json_io.h"
#include "eval/detection_statistics.h"
#include "generator/detector_model.h"

namespace csrd {

struct DetectorCalibrationOptions {
  std::string model_name = "movenet";  // the "model" the parameters carry
  uint64_t seed = 1;                   // of the simulation runs that correct the fit
  int correction_rounds = 3;
};

struct DetectorCalibration {
  DetectorParams params;
  // "format", "params", "fitted_on" (frames, images, people) and the train-set
  // statistics of the real and the calibrated simulated detections.
  Json file;
  DetectionStatistics real, simulated;  // on the frames fitted on
};

// A real detector's detections (with their id sidecar) and the annotations of the frames
// they were made on.
struct DetectorFitSet {
  std::vector<FrameAnnotation> frames;
  DetectionSet detections;
  DetectionIdSet ids;
};

// Fits on the sets together (e.g. a csrd2 and a csrd5 dataset). InputError when there are
// too few matched people to fit on.
DetectorCalibration calibrate_detector(std::vector<DetectorFitSet> sets,
                                       const DetectorCalibrationOptions& options);

}  // namespace csrd
