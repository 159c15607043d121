#include "eval/error_stats.h"

namespace csrd {

ErrorStats summarize_errors(const std::vector<PoseError>& errors) {
  ErrorStats s;
  s.expected = static_cast<int>(errors.size());
  double pos_sum = 0.0, ori_sum = 0.0;
  std::array<int, 3> pos_in{}, ori_in{};
  for (const PoseError& e : errors) {
    if (!e.scored) continue;
    ++s.scored;
    pos_sum += e.pos;
    ori_sum += e.ori_deg;
    for (size_t t = 0; t < 3; ++t) {
      pos_in[t] += e.pos < kPosThresholds[t];  // strict, as the spec says
      ori_in[t] += e.ori_deg < kOriThresholdsDeg[t];
    }
  }
  if (s.scored) {
    s.pos_avg = pos_sum / s.scored;
    s.ori_avg_deg = ori_sum / s.scored;
  }
  for (size_t t = 0; t < 3; ++t) {
    s.pos_at_percent[t] = s.expected ? 100.0 * pos_in[t] / s.expected : kNaN;
    s.ori_at_percent[t] = s.expected ? 100.0 * ori_in[t] / s.expected : kNaN;
  }
  return s;
}

double share_within_percent(const std::vector<PoseError>& errors, double threshold,
                            bool orientation) {
  if (errors.empty()) return kNaN;
  int within = 0;
  for (const PoseError& e : errors)
    if (e.scored && (orientation ? e.ori_deg : e.pos) < threshold) ++within;
  return 100.0 * within / static_cast<double>(errors.size());
}

}  // namespace csrd
