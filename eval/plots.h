// Figures drawn with OpenCV (PNG): the BEV of a frame with true and predicted cameras
// (position + field-of-view wedge) and subjects (dot + facing arrow), lines from each
// predicted subject to its matched truth, a metre grid and a legend; FPV overlays of
// detections (box + skeleton) coloured by predicted subject; a contact sheet of all
// views of a frame; accuracy-vs-threshold curves.
#pragma once

#include <filesystem>
#include <vector>

#include "eval/evaluation.h"

namespace csrd {

// An 8-bit sRGB colour of a figure.
struct Rgb8 {
  int r, g, b;
};
// The colour of predicted subject i; grey for detections no subject uses.
Rgb8 subject_colour(int predicted_index);

// The BEV figure of one frame: dataset frame + its result from evaluate().
void plot_bev(const FrameAnnotation& annotation, const FramePrediction* prediction,
              const FrameResult& result, const std::filesystem::path& png);

// Every figure of one frame into `dir`: bev_<frame>.png, fpv_<frame>_view<k>.png,
// sheet_<frame>.png (all FPV overlays side by side). `dataset_root` locates images.
std::vector<std::filesystem::path> write_frame_figures(const EvalData& data,
                                                       const EvalResult& result, int frame,
                                                       const std::filesystem::path& dataset_root,
                                                       const std::filesystem::path& dir);

// Share of cameras / subjects within d (0-3 m) and within r (0-45 deg):
// curves_position.png, curves_orientation.png and curves.csv in `dir`.
std::vector<std::filesystem::path> write_accuracy_curves(const EvalResult& result,
                                                         const std::filesystem::path& dir);

}  // namespace csrd
