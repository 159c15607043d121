#include "eval/metric_catalog.h"

#include <cstdio>
#include <map>
#include <sstream>

#include "core/error.h"
#include "core/generated_blocks.h"
#include "eval/error_stats.h"

namespace csrd {
std::string threshold_label(double t) {
  char b[32];
  std::snprintf(b, sizeof(b), "%g", t);
  return b;
}

namespace {

// The error family of one kind of estimate (cameras, subjects by id, matched subjects).
void add_error_family(std::vector<MetricInfo>& c, const std::string& prefix,
                      const std::string& what, const std::string& out_of,
                      const std::string& source) {
  c.push_back({prefix + ".Pos.Avg", MetricUnit::kMeters, true, "mean BEV position error of " + what,
               source});
  c.push_back({prefix + ".Ori.Avg", MetricUnit::kDegrees, true,
               "mean yaw error of " + what + " (wrapped to [0, 180])", source});
  for (double t : kPosThresholds)
    c.push_back({prefix + ".Pos@" + threshold_label(t), MetricUnit::kPercent, false,
                 "share of " + out_of + " with position error below " + threshold_label(t) + " m",
                 source});
  for (double t : kOriThresholdsDeg)
    c.push_back({prefix + ".Ori@" + threshold_label(t), MetricUnit::kPercent, false,
                 "share of " + out_of + " with yaw error below " + threshold_label(t) + " deg",
                 source});
}

std::vector<MetricInfo> build_catalog() {
  std::vector<MetricInfo> c;
  add_error_family(c, "Cam", "the cameras output (non-reference views)",
                   "all expected cameras (a missing camera is a miss)", "paper Table 1");
  c.push_back(
      {"Cam.Coverage", MetricUnit::kPercent, false, "cameras output / cameras expected", "csrd"});
  add_error_family(c, "Sub", "subjects scored by their representative detection's id",
                   "the scored subjects", "paper Table 2");
  add_error_family(c, "Match.Sub", "subjects matched to visible truth (Hungarian, 2 m gate)",
                   "the matched subjects", "csrd");
  for (double t : kPosThresholds) {
    const std::string d = threshold_label(t);
    c.push_back({"Match.Precision@" + d, MetricUnit::kPercent, false,
                 "predicted subjects matched within " + d + " m / predicted subjects", "csrd"});
    c.push_back({"Match.Recall@" + d, MetricUnit::kPercent, false,
                 "visible true subjects matched within " + d + " m / visible true subjects",
                 "csrd"});
    c.push_back({"Match.F1@" + d, MetricUnit::kPercent, false,
                 "harmonic mean of Match.Precision@" + d + " and Match.Recall@" + d, "csrd"});
  }
  c.push_back({"Match.MODA", MetricUnit::kPercent, false,
               "1 - (FN + FP) / GT at the 2 m gate (duplicates are false positives)", "csrd"});
  c.push_back({"Precision", MetricUnit::kPercent, false,
               "cross-view detection pairs predicted the same subject that are, mean over frames",
               "paper Table 3"});
  c.push_back({"Recall", MetricUnit::kPercent, false,
               "cross-view detection pairs of one subject predicted as such, mean over frames",
               "paper Table 3"});
  c.push_back({"F1", MetricUnit::kPercent, false,
               "association F1 per frame, mean over frames (the authors' averaging)",
               "paper Table 3"});
  c.push_back({"Assoc.Pooled.Precision", MetricUnit::kPercent, false,
               "association precision over all pairs of all frames", "csrd"});
  c.push_back({"Assoc.Pooled.Recall", MetricUnit::kPercent, false,
               "association recall over all pairs of all frames", "csrd"});
  c.push_back({"Assoc.Pooled.F1", MetricUnit::kPercent, false,
               "association F1 over all pairs of all frames", "csrd"});
  c.push_back({"GeoSim", MetricUnit::kPercent, false,
               "CSRD-R geometric similarity: cosine of the normalised pairwise-distance "
               "matrices of predicted and true subjects, mean over frames",
               "csrd"});
  return c;
}

}  // namespace

const std::vector<MetricInfo>& metric_catalog() {
  static const std::vector<MetricInfo> catalog = build_catalog();
  return catalog;
}

const MetricInfo* find_metric(const std::string& name) {
  static const std::map<std::string, const MetricInfo*> by_name = [] {
    std::map<std::string, const MetricInfo*> m;
    for (const MetricInfo& info : metric_catalog()) m.emplace(info.name, &info);
    return m;
  }();
  const auto it = by_name.find(name);
  return it == by_name.end() ? nullptr : it->second;
}

const MetricInfo& require_metric(const std::string& name, const std::string& file,
                                 const std::string& field) {
  if (const MetricInfo* info = find_metric(name)) return *info;
  std::string known;
  for (const MetricInfo& info : metric_catalog()) known += (known.empty() ? "" : ", ") + info.name;
  throw InputError(file, field, "unknown metric '" + name + "' (known: " + known + ")");
}

bool lower_is_better(const std::string& metric) {
  const MetricInfo* info = find_metric(metric);
  CSRD_CHECK(info != nullptr, "metric '" + metric + "' is not in the catalog");
  return info->lower_is_better;
}

const char* metric_unit_symbol(MetricUnit unit) {
  switch (unit) {
    case MetricUnit::kMeters:
      return "m";
    case MetricUnit::kDegrees:
      return "deg";
    case MetricUnit::kPercent:
      return "%";
  }
  return "?";
}

std::string metric_catalog_markdown() {
  std::ostringstream out;
  out << "| metric | unit | better | source | what |\n|---|---|---|---|---|\n";
  for (const MetricInfo& m : metric_catalog())
    out << "| `" << m.name << "` | " << metric_unit_symbol(m.unit) << " | "
        << (m.lower_is_better ? "lower" : "higher") << " | " << m.source << " | " << m.description
        << " |\n";
  return out.str();
}

std::string paste_metric_catalog(const std::string& text, const std::string& file) {
  return paste_generated_blocks(text, file, "csrd metrics", [&](const std::string& args) {
    if (!args.empty())
      throw InputError(file, "<!-- csrd metrics -->", "the block header takes no arguments");
    return metric_catalog_markdown();
  });
}

}  // namespace csrd
