#include "suite/regression.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.h"
#include "eval/metrics_report.h"

namespace csrd {
namespace fs = std::filesystem;

namespace {

constexpr const char* kBaselineFormat = "csrd-regression-baseline";
constexpr int kBaselineVersion = 1;

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

Json number_or_null(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

std::vector<std::string> string_list(const JsonView& v) {
  std::vector<std::string> out;
  v.expect_array();
  for (size_t i = 0; i < v.size(); ++i) out.push_back(v.at(i).as_string());
  return out;
}

}  // namespace

double default_tolerance(const std::string& metric) {
  if (ends_with(metric, "Pos.Avg")) return 0.25;
  if (ends_with(metric, "Ori.Avg")) return 2.0;
  if (metric == "GeoSim") return 1.5;
  return 2.5;
}

RegressionBaseline read_baseline(const fs::path& path) {
  const std::string file = path.string();
  if (!fs::exists(path)) throw InputError(file, "", "baseline file not found");
  const Json j = read_json_file(path);
  const JsonView v(j, file);
  v.expect_object();
  if (!v.has("format") || v.at("format").as_string() != kBaselineFormat)
    v.fail(std::string("not a csrd regression baseline (expected \"format\": \"") +
           kBaselineFormat + "\")");
  if (v.at("format_version").as_int() != kBaselineVersion)
    v.at("format_version")
        .fail("unsupported version (this csrd reads " + std::to_string(kBaselineVersion) + ")");
  RegressionBaseline b;
  b.name = v.at("name").as_string();
  if (v.has("description")) b.description = v.at("description").as_string();
  const JsonView bench = v.at("benchmark");
  bench.expect_object();
  for (const auto& [k, _] : bench.json().items())
    if (k != "preset" && k != "set" && k != "seed" && k != "detector" && k != "methods" &&
        k != "split" && k != "submissions")
      bench.at(k).fail(
          "unknown field (expected preset, set, seed, detector, methods, submissions, split)");
  b.preset = bench.at("preset").as_string();
  if (bench.has("set")) b.set = string_list(bench.at("set"));
  if (bench.has("seed")) b.seed = static_cast<uint64_t>(bench.at("seed").as_int());
  if (bench.has("detector")) b.detector = bench.at("detector").as_string();
  if (bench.has("methods")) b.methods = string_list(bench.at("methods"));
  if (bench.has("submissions")) {
    const JsonView subs = bench.at("submissions");
    subs.expect_object();
    for (const auto& [name, _] : subs.json().items())
      b.submissions[name] = subs.at(name).as_string();
  }
  if (b.methods.empty() && b.submissions.empty())
    bench.fail("needs at least one of \"methods\" or \"submissions\"");
  if (bench.has("split")) b.split = bench.at("split").as_string();
  const JsonView tol = v.at("tolerances");
  tol.expect_object();
  for (const auto& [k, _] : tol.json().items()) {
    const double t = tol.at(k).as_number();
    if (!(t >= 0)) tol.at(k).fail("tolerance must be a number >= 0");
    b.tolerances[k] = t;
  }
  b.dataset_id = v.at("dataset_id").as_string();
  const JsonView metrics = v.at("metrics");
  metrics.expect_object();
  for (const auto& [method, values] : metrics.json().items()) {
    const JsonView mv = metrics.at(method);
    mv.expect_object();
    for (const auto& [k, x] : values.items())
      b.metrics[method][k] = x.is_null() ? std::nan("") : mv.at(k).as_number();
  }
  if (v.has("history")) {
    v.at("history").expect_array();
    b.history = v.at("history").json();
  }
  return b;
}

void write_baseline(const fs::path& path, const RegressionBaseline& b) {
  Json j;
  j["format"] = kBaselineFormat;
  j["format_version"] = kBaselineVersion;
  j["name"] = b.name;
  j["description"] = b.description;
  Json bench;
  bench["preset"] = b.preset;
  bench["set"] = b.set;
  if (b.seed) bench["seed"] = *b.seed;
  bench["detector"] = b.detector;
  bench["methods"] = b.methods;
  if (!b.submissions.empty()) {
    Json subs = Json::object();
    for (const auto& [name, file] : b.submissions) subs[name] = file;
    bench["submissions"] = subs;
  }
  bench["split"] = b.split;
  j["benchmark"] = bench;
  Json tol = Json::object();
  for (const auto& [k, t] : b.tolerances) tol[k] = t;
  j["tolerances"] = tol;
  j["dataset_id"] = b.dataset_id;
  Json metrics = Json::object();
  for (const auto& [method, values] : b.metrics) {
    Json mv = Json::object();
    for (const auto& [k, x] : values) mv[k] = number_or_null(x);
    metrics[method] = mv;
  }
  j["metrics"] = metrics;
  j["history"] = b.history;
  write_json_atomic(path, j);
}

BenchRequest bench_request_of(const RegressionBaseline& b) {
  BenchRequest r;
  r.preset = b.preset;
  r.set = b.set;
  r.seed = b.seed;
  r.detector = b.detector;
  r.methods = b.methods;
  for (const auto& [name, file] : b.submissions) r.user_predictions[name] = file;
  r.split = b.split;
  return r;
}

MethodMetrics measured_metrics(const BenchResult& result) {
  MethodMetrics out;
  for (const MethodOutcome& m : result.methods) {
    const Json& metrics = m.metrics.at("metrics");
    for (const auto& [k, x] : metrics.items())
      out[m.name][k] = x.is_number() ? x.get<double>() : std::nan("");
  }
  return out;
}

const char* change_status_name(ChangeStatus s) {
  switch (s) {
    case ChangeStatus::kSame:
      return "same";
    case ChangeStatus::kBetter:
      return "better";
    case ChangeStatus::kWithinTolerance:
      return "within tolerance";
    case ChangeStatus::kWorse:
      return "WORSE";
    case ChangeStatus::kMissing:
      return "MISSING";
    case ChangeStatus::kNew:
      return "new";
  }
  return "?";
}

RegressionReport compare_to_baseline(const RegressionBaseline& b, const MethodMetrics& measured,
                                     const std::string& measured_dataset_id) {
  RegressionReport r;
  r.baseline_dataset_id = b.dataset_id;
  r.measured_dataset_id = measured_dataset_id;
  for (const auto& [method, values] : b.metrics) {
    const auto mit = measured.find(method);
    for (const auto& [metric, tol] : b.tolerances) {
      const auto bit = values.find(metric);
      if (bit == values.end()) continue;  // not reported for this method
      MetricChange c;
      c.method = method;
      c.metric = metric;
      c.baseline = bit->second;
      c.tolerance = tol;
      c.measured = std::nan("");
      if (mit != measured.end()) {
        const auto v = mit->second.find(metric);
        if (v != mit->second.end()) c.measured = v->second;
      }
      const bool was = std::isfinite(c.baseline), is = std::isfinite(c.measured);
      if (!was && !is) {
        c.status = ChangeStatus::kSame;
      } else if (was && !is) {
        c.status = ChangeStatus::kMissing;
      } else if (!was && is) {
        c.status = ChangeStatus::kNew;
      } else {
        c.delta = c.measured - c.baseline;
        // Positive `worsening` means the metric got worse, whatever its direction.
        const double worsening = lower_is_better(metric) ? c.delta : -c.delta;
        if (c.delta == 0)
          c.status = ChangeStatus::kSame;
        else if (worsening < 0)
          c.status = ChangeStatus::kBetter;
        else if (worsening <= tol)
          c.status = ChangeStatus::kWithinTolerance;
        else
          c.status = ChangeStatus::kWorse;
      }
      switch (c.status) {
        case ChangeStatus::kWorse:
          ++r.worse;
          break;
        case ChangeStatus::kMissing:
          ++r.missing;
          break;
        case ChangeStatus::kBetter:
          ++r.better;
          break;
        case ChangeStatus::kWithinTolerance:
          ++r.within;
          break;
        default:
          ++r.same;
      }
      r.changes.push_back(c);
    }
  }
  return r;
}

std::string regression_table(const RegressionReport& r, bool all) {
  auto rank = [](ChangeStatus s) {
    switch (s) {
      case ChangeStatus::kMissing:
        return 0;
      case ChangeStatus::kWorse:
        return 1;
      case ChangeStatus::kWithinTolerance:
        return 2;
      case ChangeStatus::kBetter:
        return 3;
      case ChangeStatus::kNew:
        return 4;
      default:
        return 5;
    }
  };
  std::vector<const MetricChange*> rows;
  for (const auto& c : r.changes)
    if (all || c.status != ChangeStatus::kSame) rows.push_back(&c);
  std::stable_sort(rows.begin(), rows.end(), [&](const MetricChange* a, const MetricChange* b) {
    return rank(a->status) < rank(b->status);
  });
  std::vector<std::vector<std::string>> cells;
  for (const MetricChange* c : rows) {
    char delta[32];
    std::snprintf(delta, sizeof(delta), "%+.3f", c->delta);
    cells.push_back(
        {c->method, c->metric, format_value(c->baseline, 3), format_value(c->measured, 3),
         std::isfinite(c->delta) && c->delta != 0 ? delta : "", format_value(c->tolerance, 2),
         lower_is_better(c->metric) ? "lower" : "higher", change_status_name(c->status)});
  }
  std::ostringstream out;
  if (r.baseline_dataset_id != r.measured_dataset_id)
    out << "note: the dataset changed (" << r.baseline_dataset_id << " -> " << r.measured_dataset_id
        << "): the generator or its inputs changed\n";
  if (!cells.empty())
    out << format_text_table(
        {"method", "metric", "baseline", "now", "delta", "tolerance", "better", "status"}, cells);
  out << (r.failed() ? "REGRESSION: " : "OK: ") << r.worse << " worse beyond tolerance, "
      << r.missing << " missing, " << r.within << " worse within tolerance, " << r.better
      << " better, " << r.same << " unchanged (of " << r.changes.size() << " checked)\n";
  return out.str();
}

void update_baseline(RegressionBaseline& b, const MethodMetrics& measured,
                     const std::string& dataset_id, const std::string& reason,
                     const std::string& date) {
  if (reason.empty()) throw InputError("command line", "--reason", "an update needs a reason");
  Json changed = Json::array();
  const RegressionReport r = compare_to_baseline(b, measured, dataset_id);
  for (const auto& c : r.changes)
    if (c.status != ChangeStatus::kSame)
      changed.push_back(c.method + " " + c.metric + " " + format_value(c.baseline, 3) + " -> " +
                        format_value(c.measured, 3));
  std::vector<std::string> names = b.methods;
  for (const auto& [name, _] : b.submissions) names.push_back(name);
  for (const auto& method : names) {
    const auto it = measured.find(method);
    if (it == measured.end()) continue;
    b.metrics[method] = it->second;
    for (const auto& [k, _] : it->second)
      if (!b.tolerances.count(k)) b.tolerances[k] = default_tolerance(k);
  }
  Json entry;
  entry["date"] = date;
  entry["reason"] = reason;
  entry["dataset_id"] = dataset_id;
  entry["previous_dataset_id"] = b.dataset_id;
  entry["changed"] = changed;
  b.history.push_back(entry);
  b.dataset_id = dataset_id;
}

}  // namespace csrd
