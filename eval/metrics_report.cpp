#include "eval/metrics_report.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "core/geometry.h"

namespace csrd {

namespace {
Json num(double v) { return std::isfinite(v) ? Json(round_to(v, 1e-6)) : Json(nullptr); }

std::string csv_num(double v) {
  if (!std::isfinite(v)) return "";
  char b[64];
  std::snprintf(b, sizeof(b), "%.6g", v);
  return b;
}

void add_error_stats(MetricList& m, const std::string& prefix, const ErrorStats& s) {
  m.emplace_back(prefix + ".Pos.Avg", s.pos_avg);
  m.emplace_back(prefix + ".Ori.Avg", s.ori_avg_deg);
  for (size_t t = 0; t < 3; ++t)
    m.emplace_back(prefix + ".Pos@" + threshold_label(kPosThresholds[t]), s.pos_at_percent[t]);
  for (size_t t = 0; t < 3; ++t)
    m.emplace_back(prefix + ".Ori@" + threshold_label(kOriThresholdsDeg[t]), s.ori_at_percent[t]);
}

Json stats_json(const ErrorStats& s) {
  Json j = {{"expected", s.expected},
            {"scored", s.scored},
            {"pos_avg_m", num(s.pos_avg)},
            {"ori_avg_deg", num(s.ori_avg_deg)}};
  for (size_t t = 0; t < 3; ++t)
    j["pos_at_" + threshold_label(kPosThresholds[t]) + "_percent"] = num(s.pos_at_percent[t]);
  for (size_t t = 0; t < 3; ++t)
    j["ori_at_" + threshold_label(kOriThresholdsDeg[t]) + "_percent"] = num(s.ori_at_percent[t]);
  return j;
}

Json counts_json(const PairCounts& c) { return {{"tp", c.tp}, {"fp", c.fp}, {"fn", c.fn}}; }

Json prf_json(const Prf& p) {
  return {{"precision", num(p.precision)}, {"recall", num(p.recall)}, {"f1", num(p.f1)}};
}

bool shows_id(Protocol p) { return p != Protocol::kMatch; }
bool shows_match(Protocol p) { return p != Protocol::kId; }

struct PairBreakdown {
  std::map<std::pair<int, int>, std::vector<CameraError>> cameras;  // (reference, view)
  std::map<std::pair<int, int>, PairCounts> association;            // (u, w)
};

PairBreakdown pair_breakdown(const EvalResult& r) {
  PairBreakdown b;
  for (const auto& f : r.frames) {
    for (const auto& c : f.cameras) b.cameras[{c.reference_view, c.view}].push_back(c);
    for (const auto& [pair, counts] : f.association.by_view_pair) b.association[pair].add(counts);
  }
  return b;
}

// One frame's numbers as a small EvalResult (reuses the summaries).
EvalResult frame_summary(const FrameResult& f) {
  EvalResult one;
  summarize_frames({f}, one);
  return one;
}
}  // namespace

MetricList flat_metrics(const EvalResult& r) {
  MetricList m;
  add_error_stats(m, "Cam", r.cameras);
  m.emplace_back("Cam.Coverage", r.cameras.coverage_percent());
  if (shows_id(r.protocol)) add_error_stats(m, "Sub", r.subjects_id.errors);
  if (shows_match(r.protocol)) {
    const MatchSummary& s = r.subjects_match;
    add_error_stats(m, "Match.Sub", s.errors);
    for (size_t t = 0; t < 3; ++t) {
      m.emplace_back("Match.Precision@" + threshold_label(kPosThresholds[t]),
                     s.precision_percent[t]);
      m.emplace_back("Match.Recall@" + threshold_label(kPosThresholds[t]), s.recall_percent[t]);
      m.emplace_back("Match.F1@" + threshold_label(kPosThresholds[t]), s.f1_percent[t]);
    }
    m.emplace_back("Match.MODA", s.moda_percent);
  }
  m.emplace_back("Precision", r.association.frame_mean.precision);
  m.emplace_back("Recall", r.association.frame_mean.recall);
  m.emplace_back("F1", r.association.frame_mean.f1);
  m.emplace_back("Assoc.Pooled.Precision", r.association.pooled_prf.precision);
  m.emplace_back("Assoc.Pooled.Recall", r.association.pooled_prf.recall);
  m.emplace_back("Assoc.Pooled.F1", r.association.pooled_prf.f1);
  m.emplace_back("GeoSim", r.geometric_similarity.mean_percent);
  return m;
}

std::string format_value(double v, int decimals) {
  if (!std::isfinite(v)) return "-";
  char b[64];
  std::snprintf(b, sizeof(b), "%.*f", decimals, v);
  return b;
}

std::string format_text_table(const std::vector<std::string>& headers,
                              const std::vector<std::vector<std::string>>& rows) {
  std::vector<size_t> w(headers.size());
  for (size_t c = 0; c < headers.size(); ++c) w[c] = headers[c].size();
  for (const auto& row : rows)
    for (size_t c = 0; c < row.size() && c < w.size(); ++c) w[c] = std::max(w[c], row[c].size());
  std::ostringstream out;
  auto line = [&](const std::vector<std::string>& cells) {
    out << " ";
    for (size_t c = 0; c < w.size(); ++c) {
      const std::string s = c < cells.size() ? cells[c] : "";
      out << "  " << std::string(w[c] - s.size(), ' ') << s;  // right-aligned numbers
    }
    out << "\n";
  };
  line(headers);
  for (const auto& row : rows) line(row);
  return out.str();
}

std::string metrics_table(const EvalResult& r) {
  std::ostringstream out;
  const MetricList m = flat_metrics(r);
  auto section = [&](const std::string& title, const std::string& prefix, bool exact_assoc) {
    std::vector<std::string> h;
    std::vector<std::string> v;
    for (const auto& [name, value] : m) {
      const bool take = exact_assoc ? (name == "Precision" || name == "Recall" || name == "F1")
                                    : name.rfind(prefix, 0) == 0;
      if (!take) continue;
      h.push_back(name);
      v.push_back(format_value(value));
    }
    out << title << "\n" << format_text_table(h, {v}) << "\n";
  };
  out << "csrd eval: method '" << r.method << "' on dataset " << r.dataset_id << ", split "
      << r.split << ", " << r.frames_expected << " frames (" << r.frames_predicted << " predicted";
  if (r.frames_outside_split) out << ", " << r.frames_outside_split << " outside the split ignored";
  out << "); positions m, orientations deg, rates %\n\n";

  char buf[256];
  std::snprintf(
      buf, sizeof(buf), "Camera registration (paper Table 1)   coverage %d / %d cameras = %s%%",
      r.cameras.scored, r.cameras.expected, format_value(r.cameras.coverage_percent(), 1).c_str());
  std::vector<std::string> cam_h, cam_v;
  for (const auto& [name, value] : m)
    if (name.rfind("Cam.", 0) == 0 && name != "Cam.Coverage") {
      cam_h.push_back(name);
      cam_v.push_back(format_value(value));
    }
  out << buf << "\n" << format_text_table(cam_h, {cam_v}) << "\n";

  if (shows_id(r.protocol)) {
    const IdSummary& s = r.subjects_id;
    std::snprintf(buf, sizeof(buf),
                  "Subject registration, id protocol (paper Table 2)   %d of %d predicted "
                  "subjects scored; %d false detections, %d without detections left out; %d "
                  "duplicates (not penalised)",
                  s.errors.scored, s.predicted, s.false_detections, s.without_detections,
                  s.duplicates);
    std::vector<std::string> h, v;
    for (const auto& [name, value] : m)
      if (name.rfind("Sub.", 0) == 0) {
        h.push_back(name);
        v.push_back(format_value(value));
      }
    out << buf << "\n" << format_text_table(h, {v}) << "\n";
  }
  if (shows_match(r.protocol)) {
    const MatchSummary& s = r.subjects_match;
    std::snprintf(buf, sizeof(buf),
                  "Subject registration, match protocol (strict, Hungarian, %g m gate)   %d "
                  "matched, %d FP, %d FN of %d visible subjects",
                  r.match_gate_m, s.matched, s.false_positives, s.false_negatives, s.gt);
    std::vector<std::string> h, v, h2, v2;
    for (const auto& [name, value] : m) {
      if (name.rfind("Match.Sub.", 0) == 0) {
        h.push_back(name.substr(6));
        v.push_back(format_value(value));
      } else if (name.rfind("Match.", 0) == 0) {
        h2.push_back(name.substr(6));
        v2.push_back(format_value(value));
      }
    }
    out << buf << "\n" << format_text_table(h, {v}) << format_text_table(h2, {v2}) << "\n";
  }
  const AssociationSummary& a = r.association;
  std::snprintf(buf, sizeof(buf),
                "Association (paper Table 3: mean over %d frames with pairs)   pooled over all "
                "pairs: P %s  R %s  F1 %s  (TP %lld, FP %lld, FN %lld)",
                a.frames_scored, format_value(a.pooled_prf.precision).c_str(),
                format_value(a.pooled_prf.recall).c_str(), format_value(a.pooled_prf.f1).c_str(),
                static_cast<long long>(a.pooled.tp), static_cast<long long>(a.pooled.fp),
                static_cast<long long>(a.pooled.fn));
  section(buf, "", true);
  out << "CSRD-R geometric similarity (paper Table 5 measure): GeoSim "
      << format_value(r.geometric_similarity.mean_percent) << " % over "
      << r.geometric_similarity.frames_scored << " frames\n";
  return out.str();
}

Json metrics_json(const EvalResult& r, const ReportOptions& o) {
  Json j;
  j["format"] = "csrd-metrics";
  j["format_version"] = 1;
  j["csrd_version"] = CSRD_VERSION;
  j["dataset_id"] = r.dataset_id;
  j["method"] = r.method;
  j["split"] = r.split;
  j["protocol"] = protocol_name(r.protocol);
  j["match_gate_m"] = r.match_gate_m;
  if (!o.command.empty()) j["command"] = o.command;
  if (!o.detector.empty()) j["detector"] = o.detector;
  j["units"] = {{"pos", "meters"}, {"ori", "degrees"}, {"rates", "percent"}};
  Json flat = Json::object();
  for (const auto& [name, value] : flat_metrics(r)) flat[name] = num(value);
  j["metrics"] = flat;
  const IdSummary& id = r.subjects_id;
  const MatchSummary& mt = r.subjects_match;
  const AssociationSummary& a = r.association;
  j["counts"] = {{"frames_expected", r.frames_expected},
                 {"frames_predicted", r.frames_predicted},
                 {"frames_outside_split", r.frames_outside_split},
                 {"cameras", stats_json(r.cameras)},
                 {"subjects_id",
                  {{"predicted", id.predicted},
                   {"scored", id.errors.scored},
                   {"false_detections", id.false_detections},
                   {"without_detections", id.without_detections},
                   {"duplicates", id.duplicates},
                   {"errors", stats_json(id.errors)}}},
                 {"subjects_match",
                  {{"gt_visible", mt.gt},
                   {"predicted", mt.predicted},
                   {"matched", mt.matched},
                   {"false_positives", mt.false_positives},
                   {"false_negatives", mt.false_negatives},
                   {"errors", stats_json(mt.errors)}}},
                 {"association",
                  {{"frames", a.frames},
                   {"frames_scored", a.frames_scored},
                   {"pooled", counts_json(a.pooled)}}},
                 {"geometric_similarity_frames", r.geometric_similarity.frames_scored}};
  if (o.per_pair) {
    const PairBreakdown b = pair_breakdown(r);
    Json cams = Json::array();
    for (const auto& [pair, errors] : b.cameras) {
      Json c = stats_json(summarize_cameras(errors));
      c["reference_view"] = pair.first;
      c["view"] = pair.second;
      cams.push_back(c);
    }
    Json assoc = Json::array();
    for (const auto& [pair, counts] : b.association) {
      Json c = prf_json(pooled_prf(counts));
      c["view_a"] = pair.first;
      c["view_b"] = pair.second;
      c["counts"] = counts_json(counts);
      assoc.push_back(c);
    }
    j["per_pair"] = {{"cameras", cams}, {"association", assoc}};
  }
  if (o.per_frame) {
    Json frames = Json::array();
    for (const auto& f : r.frames) {
      const EvalResult one = frame_summary(f);
      Json fj;
      fj["frame"] = f.frame;
      fj["reference_view"] = f.reference_view;
      fj["predicted"] = f.predicted;
      Json mj = Json::object();
      for (const auto& [name, value] : flat_metrics(one)) mj[name] = num(value);
      fj["metrics"] = mj;
      fj["association"] = counts_json(f.association.counts);
      fj["match"] = {{"gt_visible", f.match.gt},
                     {"predicted", f.match.predicted},
                     {"matched", f.match.matched.size()}};
      frames.push_back(fj);
    }
    j["per_frame"] = frames;
  }
  return j;
}

std::string metrics_csv(const EvalResult& r) {
  const MetricList m = flat_metrics(r);
  std::ostringstream out;
  out << "method,dataset,split,protocol";
  for (const auto& [name, v] : m) out << "," << name;
  out << "\n"
      << r.method << "," << r.dataset_id << "," << r.split << "," << protocol_name(r.protocol);
  for (const auto& [name, v] : m) out << "," << csv_num(v);
  out << "\n";
  return out.str();
}

std::string per_frame_csv(const EvalResult& r) {
  std::ostringstream out;
  bool header = false;
  for (const auto& f : r.frames) {
    EvalResult one = frame_summary(f);
    one.protocol = r.protocol;
    const MetricList m = flat_metrics(one);
    if (!header) {
      out << "frame,reference_view,predicted";
      for (const auto& [name, v] : m) out << "," << name;
      out << ",assoc_tp,assoc_fp,assoc_fn\n";
      header = true;
    }
    out << f.frame << "," << f.reference_view << "," << (f.predicted ? 1 : 0);
    for (const auto& [name, v] : m) out << "," << csv_num(v);
    out << "," << f.association.counts.tp << "," << f.association.counts.fp << ","
        << f.association.counts.fn << "\n";
  }
  return out.str();
}

std::string per_pair_csv(const EvalResult& r) {
  const PairBreakdown b = pair_breakdown(r);
  std::ostringstream out;
  out << "kind,view_a,view_b,expected,scored,Pos.Avg,Ori.Avg,Pos@0.5,Pos@1,Pos@1.5,Ori@5,Ori@10,"
         "Ori@15,tp,fp,fn,Precision,Recall,F1\n";
  for (const auto& [pair, errors] : b.cameras) {
    const ErrorStats s = summarize_cameras(errors);
    out << "camera," << pair.first << "," << pair.second << "," << s.expected << "," << s.scored
        << "," << csv_num(s.pos_avg) << "," << csv_num(s.ori_avg_deg);
    for (double v : s.pos_at_percent) out << "," << csv_num(v);
    for (double v : s.ori_at_percent) out << "," << csv_num(v);
    out << ",,,,,,\n";
  }
  for (const auto& [pair, c] : b.association) {
    const Prf p = pooled_prf(c);
    out << "association," << pair.first << "," << pair.second << ",,,,,,,,,,," << c.tp << ","
        << c.fp << "," << c.fn << "," << csv_num(p.precision) << "," << csv_num(p.recall) << ","
        << csv_num(p.f1) << "\n";
  }
  return out.str();
}

std::vector<std::filesystem::path> write_metrics_report(const std::filesystem::path& dir,
                                                        const EvalResult& r,
                                                        const ReportOptions& o) {
  std::filesystem::create_directories(dir);
  std::vector<std::filesystem::path> written;
  auto put = [&](const std::string& name, const std::string& bytes) {
    write_file_atomic(dir / name, bytes);
    written.push_back(dir / name);
  };
  put("metrics.json", dump_json(metrics_json(r, o)));
  put("metrics.csv", metrics_csv(r));
  if (o.per_frame) put("per_frame.csv", per_frame_csv(r));
  if (o.per_pair) put("per_pair.csv", per_pair_csv(r));
  return written;
}

}  // namespace csrd
