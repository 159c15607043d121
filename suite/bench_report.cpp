#include "suite/bench_report.h"

#include <openssl/evp.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.h"
#include "eval/metrics_report.h"

namespace csrd {
namespace fs = std::filesystem;

std::string png_data_uri(const fs::path& png) {
  const std::string bytes = read_file_bytes(png);
  std::string b64(4 * ((bytes.size() + 2) / 3) + 1, '\0');
  const int n = EVP_EncodeBlock(reinterpret_cast<unsigned char*>(b64.data()),
                                reinterpret_cast<const unsigned char*>(bytes.data()),
                                static_cast<int>(bytes.size()));
  b64.resize(static_cast<size_t>(n));
  return "data:image/png;base64," + b64;
}

std::string html_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

namespace {

std::string cell(const LeaderboardRow& r, const std::string& column) {
  const auto it = r.metrics.find(column);
  if (it == r.metrics.end() || !std::isfinite(it->second)) return "-";
  return format_value(it->second, 2);
}

void figure(std::ostringstream& out, const fs::path& png, const std::string& caption) {
  if (!fs::exists(png)) return;
  out << "<figure><img src=\"" << png_data_uri(png) << "\" alt=\"" << html_escape(caption)
      << "\"><figcaption>" << html_escape(caption) << "</figcaption></figure>\n";
}

// The table cell of a row's provenance; the full text is in leaderboard.md/.csv.
std::string short_source(const LeaderboardRow& r) {
  if (r.kind != "paper") return r.dataset;
  std::string s = r.source;
  if (s.rfind("paper ", 0) == 0) s = s.substr(6);
  const size_t tail = s.find(", original");
  return tail == std::string::npos ? s : s.substr(0, tail);
}

}  // namespace

std::string leaderboard_html(const Leaderboard& b) {
  std::ostringstream out;
  auto section = [&](const std::string& kind, const std::string& heading) {
    out << "<h3>" << html_escape(heading) << "</h3>\n";
    std::vector<const LeaderboardRow*> rows;
    for (const auto& r : b.rows)
      if (r.kind == kind) rows.push_back(&r);
    if (rows.empty()) {
      out << "<p>(none)</p>\n";
      return;
    }
    out << "<div class=\"wide\"><table class=\"board " << kind
        << "\">\n<tr><th>Method</th><th>Source</th>";
    for (const auto& c : b.columns)
      out << "<th title=\"" << (lower_is_better(c) ? "lower is better" : "higher is better")
          << "\">" << html_escape(c) << "</th>";
    out << "</tr>\n";
    for (const LeaderboardRow* r : rows) {
      out << "<tr><td class=\"method\">" << html_escape(r->method) << "</td><td class=\"src\">"
          << html_escape(short_source(*r)) << "</td>";
      for (const auto& c : b.columns) out << "<td class=\"num\">" << cell(*r, c) << "</td>";
      out << "</tr>\n";
    }
    out << "</table></div>\n";
  };
  section("paper", "Paper (original CSRD data, as printed; not measured by csrd)");
  section("measured", "Measured by csrd");
  return out.str();
}

void write_bench_report_html(const BenchResult& result, const Leaderboard& board,
                             const std::string& command, const fs::path& figures_dir,
                             const fs::path& html) {
  std::ostringstream out;
  out << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>csrd bench "
      << html_escape(result.dataset_id) << "</title>\n<style>\n"
      << "body{font-family:sans-serif;margin:2em;max-width:1600px;color:#222}\n"
      << "table{border-collapse:collapse;margin:0.5em 0 1.5em}\n"
      << "th,td{border:1px solid #bbb;padding:3px 7px;font-size:13px}\n"
      << "th{background:#eef}\ntd.num{text-align:right;font-variant-numeric:tabular-nums}\n"
      << "td.src{color:#666;font-size:11px;white-space:nowrap}\n"
      << "td.method{white-space:nowrap}\ntable.paper td{background:#fafafa}\n"
      << "div.wide{overflow-x:auto}\n"
      << "code{background:#f3f3f3;padding:1px 4px}\n"
      << "figure{display:inline-block;margin:0.5em;vertical-align:top}\n"
      << "figure img{max-width:700px;border:1px solid #ccc}\n"
      << "figcaption{font-size:12px;color:#555}\n</style>\n</head>\n<body>\n";
  out << "<h1>csrd bench: " << html_escape(board.title) << "</h1>\n";
  out << "<p>Dataset <code>" << html_escape(result.dataset_id) << "</code> ("
      << html_escape(result.dataset_dir.string()) << "), detections <code>"
      << html_escape(result.detections.string()) << "</code>.<br>Command: <code>"
      << html_escape(command) << "</code></p>\n";
  if (!board.note.empty()) out << "<p>" << html_escape(board.note) << "</p>\n";
  out << "<h2>Leaderboard</h2>\n" << leaderboard_html(board);

  out << "<h2>Dataset statistics</h2>\n<p>The evaluated split's annotations beside the paper's "
         "dataset table (<code>dataset_statistics.json</code>; <code>csrd stats</code> prints "
         "them for any dataset).</p>\n"
      << statistics_html(result.dataset_statistics);

  out << "<h2>Stages</h2>\n<table><tr><th>stage</th><th>seconds</th><th></th><th>detail</th></"
         "tr>\n";
  for (const StageTiming& s : result.stages)
    out << "<tr><td>" << html_escape(s.stage) << "</td><td class=\"num\">"
        << format_value(s.seconds, 1) << "</td><td>" << (s.cached ? "cached" : "run") << "</td><td>"
        << html_escape(s.detail) << "</td></tr>\n";
  out << "</table>\n";

  out << "<h2>Methods</h2>\n<table><tr><th>method</th><th>frames "
         "predicted</th><th>metrics</th></tr>\n";
  for (const MethodOutcome& m : result.methods) {
    const std::string rel = fs::relative(m.metrics_file, html.parent_path()).string();
    out << "<tr><td>" << html_escape(m.name) << (m.user ? " (submission)" : "")
        << "</td><td class=\"num\">" << m.result.frames_predicted << " / "
        << m.result.frames_expected << "</td><td><a href=\"" << html_escape(rel) << "\">"
        << html_escape(rel) << "</a></td></tr>\n";
  }
  out << "</table>\n";

  out << "<h2>Accuracy vs threshold</h2>\n";
  for (const MethodOutcome& m : result.methods) {
    const fs::path dir = html.parent_path() / "methods" / m.name;
    out << "<h3>" << html_escape(m.name) << "</h3>\n";
    figure(out, dir / "curves_position.png", m.name + ": share within d (cameras, subjects)");
    figure(out, dir / "curves_orientation.png", m.name + ": share within r degrees");
  }

  out << "<h2>Frames</h2>\n";
  std::vector<fs::path> files;
  if (fs::exists(figures_dir))
    for (const auto& e : fs::directory_iterator(figures_dir))
      if (e.path().extension() == ".png") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const std::string prefix : {"bev_", "sheet_"})
    for (const fs::path& f : files)
      if (f.filename().string().rfind(prefix, 0) == 0)
        figure(out, f,
               (prefix == std::string("bev_") ? "BEV (reference ego frame) " : "FPV views ") +
                   f.stem().string());
  out << "</body>\n</html>\n";
  write_file_atomic(html, out.str());
}

}  // namespace csrd
