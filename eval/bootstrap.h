// Spread of the metrics at a benchmark's size: a bootstrap over frames. The evaluated
// frames are drawn with replacement, every metric is recomputed from the drawn frames
// (summarize_frames + flat_metrics, so pooled metrics pool as they do in a report), and
// the standard deviation over the resamples says how far a metric moves when some
// frames come out differently. Regression baselines derive their tolerances from it.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "eval/evaluation.h"

namespace csrd {

struct BootstrapOptions {
  int resamples = 200;
  uint64_t seed = 1;  // the draws are a pure function of (seed, number of frames)
};

// Frame indices of resample b (0 <= b < resamples): n draws from [0, n) with replacement.
std::vector<int> bootstrap_draw(int frames, int resample, uint64_t seed);

// Metric name -> standard deviation (n - 1 denominator) of the metric over the resamples,
// for every metric flat_metrics reports. NaN when fewer than two resamples give a finite
// value (e.g. a metric with nothing to score, or a result without frames).
std::map<std::string, double> bootstrap_sd(const EvalResult& result,
                                           const BootstrapOptions& options);

}  // namespace csrd
