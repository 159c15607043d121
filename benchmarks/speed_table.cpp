#include "benchmarks/speed_table.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <vector>

#include "core/error.h"
#include "core/generated_blocks.h"

namespace csrd::speed {
namespace {

// 3 significant digits, SI suffix from 1,000 on (1.23 M).
std::string number(double v) {
  char buf[64];
  const double a = std::fabs(v);
  if (a >= 1e9)
    std::snprintf(buf, sizeof buf, "%.3g G", v / 1e9);
  else if (a >= 1e6)
    std::snprintf(buf, sizeof buf, "%.3g M", v / 1e6);
  else if (a >= 1e3)
    std::snprintf(buf, sizeof buf, "%.3g k", v / 1e3);
  else
    std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// A time in Google Benchmark's unit shown in the unit that keeps it in [1, 1000).
std::string duration(double value, const std::string& unit) {
  double ns = value;
  if (unit == "us") ns = value * 1e3;
  if (unit == "ms") ns = value * 1e6;
  if (unit == "s") ns = value * 1e9;
  const char* units[] = {"ns", "us", "ms", "s"};
  int u = 0;
  while (u < 3 && std::fabs(ns) >= 1000.0) ns /= 1000.0, ++u;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3g %s", ns, units[u]);
  return buf;
}

// Keys Google Benchmark writes for every run; everything else is a counter.
bool is_standard_key(const std::string& k) {
  static const char* keys[] = {"name",
                               "family_index",
                               "per_family_instance_index",
                               "run_name",
                               "run_type",
                               "repetitions",
                               "repetition_index",
                               "threads",
                               "iterations",
                               "real_time",
                               "cpu_time",
                               "time_unit",
                               "items_per_second",
                               "bytes_per_second",
                               "aggregate_name",
                               "aggregate_unit",
                               "label",
                               "error_occurred",
                               "error_message"};
  for (const char* s : keys)
    if (k == s) return true;
  return false;
}

std::string context_value(const JsonView& ctx, const char* key) {
  if (!ctx.has(key)) return "?";
  const Json& j = ctx.json().at(key);
  if (j.is_string()) return j.get<std::string>();
  if (j.is_array()) {  // load_avg
    std::string out;
    for (const Json& e : j) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.2f", e.is_number() ? e.get<double>() : 0.0);
      out += (out.empty() ? "" : " / ") + std::string(buf);
    }
    return out;
  }
  return j.dump();
}

// The benchmark's own name: Google Benchmark appends run options ("/min_time:4.000",
// "/real_time") as extra path segments.
std::string display_name(const std::string& run_name) {
  std::string out;
  size_t start = 0;
  while (start <= run_name.size()) {
    const size_t end = std::min(run_name.find('/', start), run_name.size());
    const std::string part = run_name.substr(start, end - start);
    const bool option = part == "real_time" || part == "process_time" ||
                        part.rfind("min_time:", 0) == 0 || part.rfind("iterations:", 0) == 0 ||
                        part.rfind("repeats:", 0) == 0 || part.rfind("threads:", 0) == 0;
    if (!option) out += (out.empty() ? "" : "/") + part;
    start = end + 1;
  }
  return out;
}

// The paper's rates for its method on one GPU (BEVSee, supplementary material, time-efficiency
// table; CSRD-II, two views), the row bevsee_two_view_frames is compared with: its "overall"
// covers what that benchmark runs (VTM, association, SAM, registration).
constexpr const char* kPaperSpeedRow =
    "| paper: BEVSee on an RTX 3090 GPU, two-view frames | | frames/s: overall 35.2, VTM 126, "
    "association 51.2, SAM 1.49 k, registration 3.42 k |";

}  // namespace

std::string speed_markdown(const Json& results, const std::string& source, bool run_state) {
  const JsonView root(results, source);
  const JsonView ctx = root.at("context");
  std::ostringstream out;
  out << "Machine: " << context_value(ctx, "cpu_model") << " at "
      << context_value(ctx, "mhz_per_cpu") << " MHz, " << context_value(ctx, "num_cpus")
      << " logical CPUs (TBB threads " << context_value(ctx, "tbb_threads") << ")";
  if (run_state)
    out << ", load average " << context_value(ctx, "load_avg") << " (1 / 5 / 15 min) at start; "
        << context_value(ctx, "date");
  out << ".\n\n";
  out << "Frames: " << context_value(ctx, "dataset_id") << ", " << context_value(ctx, "frames")
      << " frames x " << context_value(ctx, "views") << " views + top, "
      << context_value(ctx, "image_size") << ", spp " << context_value(ctx, "samples_per_pixel")
      << ", " << context_value(ctx, "people") << " people, " << context_value(ctx, "detections")
      << " detections (pifpaf model); pipeline weights of " << context_value(ctx, "pipeline_models")
      << ".\n";

  // Rows in run order; with repetitions the median aggregate replaces the runs.
  const JsonView runs = root.at("benchmarks");
  bool has_aggregates = false;
  for (size_t i = 0; i < runs.size(); ++i)
    if (runs.at(i).json().value("run_type", "") == "aggregate") has_aggregates = true;
  std::vector<std::string> stages;
  std::map<std::string, std::vector<std::string>> rows;
  for (size_t i = 0; i < runs.size(); ++i) {
    const Json& r = runs.at(i).json();
    if (has_aggregates && r.value("aggregate_name", "") != "median") continue;
    const std::string name = display_name(r.value("run_name", r.value("name", "?")));
    const std::string stage = name.substr(0, name.find('/'));
    if (!rows.count(stage)) stages.push_back(stage);
    if (r.value("error_occurred", false)) {
      rows[stage].push_back("| " + name + " | error: " + r.value("error_message", "") + " | |");
      continue;
    }
    std::string counters;
    for (const auto& [key, value] : r.items()) {
      if (is_standard_key(key) || !value.is_number()) continue;
      counters += (counters.empty() ? "" : ", ") + key + " " + number(value.get<double>());
    }
    rows[stage].push_back("| " + name.substr(name.find('/') + 1) + " | " +
                          duration(r.at("real_time").get<double>(), r.value("time_unit", "ns")) +
                          " | " + counters + " |");
  }
  for (const std::string& stage : stages) {
    out << "\n**" << stage << "**\n\n| benchmark | time / iteration | counters |\n|---|---:|---|\n";
    for (const std::string& row : rows[stage]) out << row << "\n";
    if (stage == "pipeline") out << kPaperSpeedRow << "\n";
  }
  if (has_aggregates) out << "\n(median of the repetitions)\n";
  return out.str();
}

std::string paste_speed_tables(const std::string& text, const std::string& file,
                               const std::function<Json(const std::string&)>& load) {
  return paste_generated_blocks(text, file, "csrd_speed", [&](const std::string& header) {
    std::istringstream args(header);
    std::string flag, path, extra;
    if (!(args >> flag >> path) || flag != "--markdown" || (args >> extra))
      throw InputError(file, "<!-- csrd_speed -->",
                       "expected '--markdown PATH' in the block header, got '" + header + "'");
    return speed_markdown(load(path), path, /*run_state=*/false);
  });
}

}  // namespace csrd::speed
