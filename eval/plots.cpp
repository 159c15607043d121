#include "eval/plots.h"

namespace csrd {
Rgb subject_colour(int) { return {0, 0, 0}; }
void plot_bev(const FrameAnnotation&, const FramePrediction*, const FrameResult&,
              const std::filesystem::path&) {}
void plot_fpv(const FrameAnnotation&, const FrameDetections&, const FrameDetectionIds*,
              const FramePrediction*, int, const std::filesystem::path&,
              const std::filesystem::path&) {}
std::vector<std::filesystem::path> write_frame_figures(const EvalData&, const EvalResult&, int,
                                                       const std::filesystem::path&,
                                                       const std::filesystem::path&) {
  return {};
}
std::vector<std::filesystem::path> write_accuracy_curves(const EvalResult&,
                                                         const std::filesystem::path&) {
  return {};
}
}  // namespace csrd
