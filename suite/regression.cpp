#include "suite/regression.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.h"
#include "eval/bootstrap.h"
#include "eval/metrics_report.h"

namespace csrd {
namespace fs = std::filesystem;

namespace {

constexpr const char* kBaselineFormat = "csrd-regression-baseline";
constexpr int kBaselineVersion = 2;  // 2: per-method tolerances, tolerance_rule, fingerprints

Json number_or_null(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

std::vector<std::string> string_list(const JsonView& v) {
  std::vector<std::string> out;
  v.expect_array();
  for (size_t i = 0; i < v.size(); ++i) out.push_back(v.at(i).as_string());
  return out;
}

double read_tolerance(const JsonView& v) {
  const double t = v.as_number();
  if (!(t >= 0)) v.fail("tolerance must be a number >= 0");
  return t;
}

}  // namespace

std::optional<double> tolerance_for(const RegressionBaseline& b, const std::string& method,
                                    const std::string& metric) {
  if (const auto m = b.method_tolerances.find(method); m != b.method_tolerances.end())
    if (const auto t = m->second.find(metric); t != m->second.end()) return t->second;
  if (const auto t = b.tolerances.find(metric); t != b.tolerances.end()) return t->second;
  return std::nullopt;
}

RegressionBaseline read_baseline(const fs::path& path) {
  const std::string file = path.string();
  if (!fs::exists(path)) throw InputError(file, "", "baseline file not found");
  return baseline_from_json(read_json_file(path), file);
}

RegressionBaseline baseline_from_json(const Json& j, const std::string& file) {
  const JsonView v(j, file);
  v.expect_object();
  if (!v.has("format") || v.at("format").as_string() != kBaselineFormat)
    v.fail(std::string("not a csrd regression baseline (expected \"format\": \"") +
           kBaselineFormat + "\")");
  const int version = v.at("format_version").as_int();
  if (version < 1 || version > kBaselineVersion)
    v.at("format_version")
        .fail("unsupported version (this csrd reads 1 to " + std::to_string(kBaselineVersion) +
              ")");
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
  if (bench.has("split"))
    b.split = Split::parse(bench.at("split").as_string(), file, bench.at("split").path());
  // Format 1: metric -> tolerance. Format 2 adds method -> {metric -> tolerance}.
  const JsonView tol = v.at("tolerances");
  tol.expect_object();
  for (const auto& [k, x] : tol.json().items()) {
    if (version >= 2 && x.is_object()) {
      const JsonView mt = tol.at(k);
      for (const auto& [metric, _] : x.items()) {
        if (!find_metric(metric)) mt.at(metric).fail("unknown metric");
        b.method_tolerances[k][metric] = read_tolerance(mt.at(metric));
      }
    } else {
      if (!find_metric(k)) tol.at(k).fail("unknown metric");
      b.tolerances[k] = read_tolerance(tol.at(k));
    }
  }
  if (version >= 2 && v.has("tolerance_rule"))
    b.tolerance_rule = read_tolerance_rule(v.at("tolerance_rule"));
  b.dataset_id = v.at("dataset_id").as_string();
  if (version >= 2 && v.has("fingerprints"))
    b.fingerprints = read_fingerprints(v.at("fingerprints"));
  const JsonView metrics = v.at("metrics");
  metrics.expect_object();
  for (const auto& [method, values] : metrics.json().items()) {
    const JsonView mv = metrics.at(method);
    mv.expect_object();
    for (const auto& [k, x] : values.items()) {
      if (!find_metric(k)) mv.at(k).fail("unknown metric (`csrd metrics` lists them)");
      b.metrics[method][k] = x.is_null() ? std::nan("") : mv.at(k).as_number();
    }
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
  bench["split"] = b.split.name();
  j["benchmark"] = bench;
  if (b.tolerance_rule) j["tolerance_rule"] = tolerance_rule_json(*b.tolerance_rule);
  Json tol = Json::object();
  for (const auto& [k, t] : b.tolerances) tol[k] = t;
  for (const auto& [method, values] : b.method_tolerances) {
    Json mt = Json::object();
    for (const auto& [k, t] : values) mt[k] = t;
    tol[method] = mt;
  }
  j["tolerances"] = tol;
  j["dataset_id"] = b.dataset_id;
  if (b.fingerprints) j["fingerprints"] = fingerprints_json(*b.fingerprints);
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

MethodMetrics metric_spreads(const BenchResult& result, const ToleranceRule& rule) {
  BootstrapOptions options;
  options.resamples = rule.resamples;
  options.seed = rule.seed;
  MethodMetrics out;
  for (const MethodOutcome& m : result.methods)
    for (const auto& [k, sd] : bootstrap_sd(m.result, options)) out[m.name][k] = sd;
  return out;
}

bool RegressionReport::moved() const {
  for (const auto& c : changes)
    if (c.status != ChangeStatus::kSame) return true;
  return false;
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
                                     const std::string& measured_dataset_id,
                                     const BenchFingerprints* fingerprints) {
  RegressionReport r;
  r.baseline_dataset_id = b.dataset_id;
  r.measured_dataset_id = measured_dataset_id;
  if (fingerprints) r.inputs = diagnose_inputs(b.fingerprints, *fingerprints);
  for (const auto& [method, values] : b.metrics) {
    const auto mit = measured.find(method);
    for (const auto& [metric, value] : values) {
      const std::optional<double> tol = tolerance_for(b, method, metric);
      if (!tol) continue;  // not checked
      MetricChange c;
      c.method = method;
      c.metric = metric;
      c.baseline = value;
      c.tolerance = *tol;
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
        else if (worsening <= c.tolerance)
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
  // What changed comes before how much: different data is not a worse method.
  if (r.inputs && r.moved()) out << r.inputs->text << "\n";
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

void update_baseline(RegressionBaseline& b, const BaselineMeasurement& m, const std::string& reason,
                     const std::string& date) {
  if (reason.empty()) throw InputError("command line", "--reason", "an update needs a reason");
  Json changed = Json::array();
  const RegressionReport r = compare_to_baseline(b, m.metrics, m.dataset_id);
  for (const auto& c : r.changes)
    if (c.status != ChangeStatus::kSame)
      changed.push_back(c.method + " " + c.metric + " " + format_value(c.baseline, 3) + " -> " +
                        format_value(c.measured, 3));
  std::vector<std::string> names = b.methods;
  for (const auto& [name, _] : b.submissions) names.push_back(name);
  const auto listed = [&](const std::string& method) {
    return std::find(names.begin(), names.end(), method) != names.end();
  };
  for (auto it = b.metrics.begin(); it != b.metrics.end();) {
    if (listed(it->first)) {
      ++it;
      continue;
    }
    changed.push_back("removed " + it->first + " (no longer in the benchmark)");
    b.method_tolerances.erase(it->first);
    it = b.metrics.erase(it);
  }
  if (!b.tolerance_rule) {
    changed.push_back(std::string("tolerances: ") +
                      (b.tolerances.empty() ? "none" : "fixed per metric") +
                      " -> k x bootstrap standard deviation per method");
    b.tolerance_rule = ToleranceRule{};
  }
  const ToleranceRule& rule = *b.tolerance_rule;
  for (const auto& method : names) {
    const auto it = m.metrics.find(method);
    if (it == m.metrics.end()) continue;
    b.metrics[method] = it->second;
    const auto spread = m.spreads.find(method);
    std::map<std::string, double>& tol = b.method_tolerances[method];
    tol.clear();
    for (const auto& [k, _] : it->second) {
      double sd = std::nan("");
      if (spread != m.spreads.end())
        if (const auto s = spread->second.find(k); s != spread->second.end()) sd = s->second;
      tol[k] = tolerance_from_spread(rule, k, sd);
    }
  }
  // Every method carries its own from now on (a method not measured keeps what applied).
  for (const auto& [method, values] : b.metrics)
    if (!b.method_tolerances.count(method))
      for (const auto& [k, _] : values)
        if (const auto t = b.tolerances.find(k); t != b.tolerances.end())
          b.method_tolerances[method][k] = t->second;
  b.tolerances.clear();
  Json entry;
  entry["date"] = date;
  entry["reason"] = reason;
  entry["dataset_id"] = m.dataset_id;
  entry["previous_dataset_id"] = b.dataset_id;
  if (m.fingerprints) {
    entry["build"] = m.fingerprints->build;
    entry["machine"] = m.fingerprints->machine;
  }
  entry["changed"] = changed;
  b.history.push_back(entry);
  b.dataset_id = m.dataset_id;
  if (m.fingerprints) b.fingerprints = m.fingerprints;
}

}  // namespace csrd
