#include "eval/bootstrap.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/rng.h"
#include "eval/metrics_report.h"

namespace csrd {

namespace {
constexpr uint64_t kBootstrapStream = 0x424f4f54ull;  // "BOOT"
}  // namespace

std::vector<int> bootstrap_draw(int frames, int resample, uint64_t seed) {
  std::vector<int> out;
  if (frames <= 0) return out;
  // One stream per resample: resample b is the same whatever the number of resamples.
  Rng rng = Rng::stream({seed, kBootstrapStream, static_cast<uint64_t>(resample)});
  out.reserve(frames);
  for (int i = 0; i < frames; ++i) out.push_back(rng.uniform_int(0, frames - 1));
  return out;
}

std::map<std::string, double> bootstrap_sd(const EvalResult& result,
                                           const BootstrapOptions& options) {
  CSRD_CHECK(options.resamples >= 0, "negative number of bootstrap resamples");
  // Welford's running mean and squared deviations per metric, over finite values only.
  struct Running {
    int n = 0;
    double mean = 0, m2 = 0;
  };
  std::map<std::string, Running> acc;
  for (const auto& [name, _] : flat_metrics(result)) acc[name];
  const int n = static_cast<int>(result.frames.size());
  if (n > 0) {
    std::vector<FrameResult> sample(n);
    for (int b = 0; b < options.resamples; ++b) {
      const std::vector<int> draw = bootstrap_draw(n, b, options.seed);
      for (int i = 0; i < n; ++i) sample[i] = result.frames[draw[i]];
      EvalResult r;
      r.protocol = result.protocol;  // decides which metrics flat_metrics lists
      r.match_gate_m = result.match_gate_m;
      summarize_frames(sample, r);
      for (const auto& [name, value] : flat_metrics(r)) {
        if (!std::isfinite(value)) continue;
        Running& a = acc[name];
        ++a.n;
        const double d = value - a.mean;
        a.mean += d / a.n;
        a.m2 += d * (value - a.mean);
      }
    }
  }
  std::map<std::string, double> out;
  for (const auto& [name, a] : acc)
    out[name] = a.n >= 2 ? std::sqrt(std::max(0.0, a.m2 / (a.n - 1))) : std::nan("");
  return out;
}

}  // namespace csrd
