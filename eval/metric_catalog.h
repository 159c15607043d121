// Every metric csrd reports, in report order: name (the paper's column names plus
// csrd's own), unit, direction and what it measures. flat_metrics names its values from
// here; leaderboards, the bench report, the regression check (tolerance floors by unit)
// and `csrd metrics` read it; a name outside it is refused where a user gave it.
#pragma once

#include <string>
#include <vector>

namespace csrd {

enum class MetricUnit { kMeters, kDegrees, kPercent };

struct MetricInfo {
  std::string name;  // "Cam.Pos.Avg", "Sub.Ori@10", "F1"
  MetricUnit unit = MetricUnit::kPercent;
  bool lower_is_better = false;  // errors; rates and similarities are higher-is-better
  std::string description;
  std::string source;  // "paper Table 1" or "csrd"
};

const std::vector<MetricInfo>& metric_catalog();

// nullptr for a name not in the catalog.
const MetricInfo* find_metric(const std::string& name);

// The entry of `name`; throws InputError(file, field) listing the known names otherwise.
const MetricInfo& require_metric(const std::string& name, const std::string& file,
                                 const std::string& field);

// The catalog entry's direction; `metric` must be a catalog name (names from files and
// flags are checked where they are read).
bool lower_is_better(const std::string& metric);

// A threshold as metric names spell it: 0.5 -> "0.5", 1 -> "1", 10 -> "10".
std::string threshold_label(double threshold);

// "m", "deg" or "%".
const char* metric_unit_symbol(MetricUnit unit);

// The catalog as a Markdown table (`csrd metrics`).
std::string metric_catalog_markdown();

// `text` with the body of every "<!-- csrd metrics -->" block replaced by the table
// (core/generated_blocks.h; `csrd metrics --paste-into FILE`).
std::string paste_metric_catalog(const std::string& text, const std::string& file);

}  // namespace csrd
