#include "eval/leaderboard.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "core/error.h"
#include "core/generated_blocks.h"
#include "core/geometry.h"
#include "eval/error_stats.h"
#include "eval/metrics_report.h"

namespace csrd {

namespace {

const char* kOriginal2 = "original CSRD-II (Unity/PersonX)";
const char* kOriginal5 = "original CSRD-V (Unity/PersonX)";

// Rows of a board in display order: sorted by the metric (best first, n/a last) or
// kept in file order.
std::vector<const LeaderboardRow*> ordered(const Leaderboard& b, const std::string& kind,
                                           const std::string& sort_metric) {
  std::vector<const LeaderboardRow*> rows;
  for (const auto& r : b.rows)
    if (r.kind == kind) rows.push_back(&r);
  if (sort_metric.empty()) return rows;
  const bool lower = lower_is_better(sort_metric);
  auto value = [&](const LeaderboardRow* r) {
    auto it = r->metrics.find(sort_metric);
    return it == r->metrics.end() ? kNaN : it->second;
  };
  std::stable_sort(rows.begin(), rows.end(), [&](const LeaderboardRow* a, const LeaderboardRow* c) {
    const double va = value(a), vc = value(c);
    if (!std::isfinite(va)) return false;
    if (!std::isfinite(vc)) return true;
    return lower ? va < vc : va > vc;
  });
  return rows;
}

std::string cell(const LeaderboardRow& r, const std::string& metric) {
  auto it = r.metrics.find(metric);
  return it == r.metrics.end() ? "-" : format_value(it->second);
}

std::string md_escape(std::string s) {
  for (size_t i = 0; (i = s.find('|', i)) != std::string::npos; i += 2) s.replace(i, 1, "\\|");
  return s;
}

std::string csv_escape(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}
}  // namespace

Json to_json(const Leaderboard& b) {
  Json rows = Json::array();
  for (const auto& r : b.rows) {
    Json m = Json::object();
    for (const auto& c : b.columns) {
      auto it = r.metrics.find(c);
      if (it != r.metrics.end())
        m[c] = std::isfinite(it->second) ? Json(it->second) : Json(nullptr);
    }
    for (const auto& [k, v] : r.metrics)  // metrics beyond the columns are kept too
      if (!m.contains(k)) m[k] = std::isfinite(v) ? Json(round_to(v, 1e-6)) : Json(nullptr);
    Json row = {
        {"kind", r.kind}, {"method", r.method}, {"source", r.source}, {"dataset", r.dataset}};
    if (!r.command.empty()) row["command"] = r.command;
    row["metrics"] = m;
    rows.push_back(row);
  }
  return {{"format", "csrd-leaderboard"},
          {"format_version", 1},
          {"board", b.board},
          {"title", b.title},
          {"note", b.note},
          {"columns", b.columns},
          {"rows", rows}};
}

Leaderboard leaderboard_from_json(const Json& json, const std::string& file) {
  const JsonView root(json, file);
  root.expect_object();
  if (root.at("format").as_string() != "csrd-leaderboard")
    root.at("format").fail("not a csrd leaderboard file");
  Leaderboard b;
  b.board = root.at("board").as_string();
  b.title = root.at("title").as_string();
  if (root.has("note")) b.note = root.at("note").as_string();
  const JsonView cols = root.at("columns");
  for (size_t i = 0; i < cols.size(); ++i) {
    b.columns.push_back(cols.at(i).as_string());
    if (!find_metric(b.columns.back()))
      cols.at(i).fail("unknown metric (`csrd metrics` lists them)");
  }
  const JsonView rows = root.at("rows");
  for (size_t i = 0; i < rows.size(); ++i) {
    const JsonView r = rows.at(i);
    LeaderboardRow row;
    row.kind = r.at("kind").as_string();
    if (row.kind != "paper" && row.kind != "measured")
      r.at("kind").fail("expected paper or measured");
    row.method = r.at("method").as_string();
    row.source = r.at("source").as_string();
    row.dataset = r.at("dataset").as_string();
    if (r.has("command")) row.command = r.at("command").as_string();
    const JsonView m = r.at("metrics");
    m.expect_object();
    for (const auto& [k, v] : m.json().items()) {
      if (!find_metric(k)) m.at(k).fail("unknown metric (`csrd metrics` lists them)");
      row.metrics[k] = v.is_null() ? kNaN : m.at(k).as_number();
    }
    b.rows.push_back(std::move(row));
  }
  return b;
}

Leaderboard read_leaderboard(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path))
    throw InputError(path.string(), "--board", "leaderboard file does not exist");
  return leaderboard_from_json(read_json_file(path), path.string());
}

void write_leaderboard(const std::filesystem::path& path, const Leaderboard& b) {
  write_json_atomic(path, to_json(b));
}

std::filesystem::path leaderboard_path(const std::string& board) {
  // A bare name is a committed board (csrd2, csrd5, csrd2_seed31, ...); anything else a path.
  const bool bare = !board.empty() && board.find('/') == std::string::npos &&
                    board.find('.') == std::string::npos;
  if (bare) {
    const char* env = std::getenv("CSRD_DATA_DIR");
    const std::filesystem::path dir = env && *env
                                          ? std::filesystem::path(env) / "eval" / "leaderboards"
                                          : std::filesystem::path(CSRD_LEADERBOARD_DIR);
    return dir / (board + ".json");
  }
  return board;
}

Leaderboard leaderboard_from_paper_results(const Json& ref, const std::string& board) {
  const std::string file = "paper-results.json";
  const JsonView root(ref, file);
  Leaderboard b;
  b.board = board;
  std::vector<std::string> tables;
  std::string dataset;
  if (board == "csrd2") {
    b.title = "CSRD-II style: 2 views (camera and subject registration, association)";
    tables = {"camera_registration_csrd2", "subject_registration_csrd2", "association_csrd2"};
    dataset = kOriginal2;
  } else if (board == "csrd5") {
    b.title = "CSRD-V style: 5 views (multi-view registration)";
    tables = {"multiview_csrd5"};
    dataset = kOriginal5;
  } else {
    throw InputError("command line", "--board", "paper rows exist for csrd2 and csrd5 only");
  }
  b.note = "Paper rows: " + root.at("source").as_string() +
           " Measured rows: csrd eval on a csrd dataset (named per row). Rates in percent, "
           "positions in meters, orientations in degrees.";
  for (const auto& t : tables) {
    const JsonView table = root.at(t);
    const std::string label = table.at("table").as_string();
    std::vector<std::string> cols;
    for (size_t i = 0; i < table.at("columns").size(); ++i)
      cols.push_back(table.at("columns").at(i).as_string());
    for (const auto& c : cols)
      if (std::find(b.columns.begin(), b.columns.end(), c) == b.columns.end())
        b.columns.push_back(c);
    const JsonView rows = table.at("rows");
    rows.expect_object();
    for (const auto& item : rows.json().items()) {
      // A named copy: lambdas cannot capture structured bindings in C++17 (clang).
      const std::string method = item.key();
      const JsonView v = rows.at(method);
      v.expect_array(cols.size());
      auto it = std::find_if(b.rows.begin(), b.rows.end(),
                             [&](const LeaderboardRow& r) { return r.method == method; });
      if (it == b.rows.end()) {
        LeaderboardRow r;
        r.kind = "paper";
        r.method = method;
        r.source = "paper " + label + ", original CSRD";
        r.dataset = dataset;
        b.rows.push_back(r);
        it = std::prev(b.rows.end());
      } else {
        it->source.insert(it->source.size() - std::string(", original CSRD").size(), ", " + label);
      }
      for (size_t i = 0; i < cols.size(); ++i)
        it->metrics[cols[i]] = item.value()[i].is_null() ? kNaN : v.at(i).as_number();
    }
  }
  return b;
}

void add_measured_row(Leaderboard& b, const Json& metrics_json, const std::string& name,
                      const std::string& command, const std::string& file, bool supersede) {
  const JsonView root(metrics_json, file);
  root.expect_object();
  if (!root.has("format") || root.at("format").as_string() != "csrd-metrics")
    root.fail("not a metrics.json written by csrd eval");
  LeaderboardRow r;
  r.kind = "measured";
  r.method = name.empty() ? root.at("method").as_string() : name;
  r.dataset = root.at("dataset_id").as_string();
  // The csrd version says which generator and pipeline the numbers belong to: a dataset id
  // from another version names data the current code does not make.
  const std::string version =
      root.has("csrd_version") ? "csrd " + root.at("csrd_version").as_string() + ", " : "";
  const std::string detector =
      root.has("detector") ? ", detector " + root.at("detector").as_string() : "";
  r.source = "measured on " + r.dataset + " (" + version + "split " + root.at("split").as_string() +
             ", protocol " + root.at("protocol").as_string() + detector + ")";
  r.command = !command.empty()      ? command
              : root.has("command") ? root.at("command").as_string()
                                    : "";
  const JsonView m = root.at("metrics");
  m.expect_object();
  for (const auto& [k, v] : m.json().items()) {
    if (!find_metric(k)) m.at(k).fail("unknown metric (`csrd metrics` lists them)");
    r.metrics[k] = v.is_null() ? kNaN : m.at(k).as_number();
  }
  if (supersede) {
    // Keep the method's place on the board: the new row takes its first old row's slot.
    auto first = std::find_if(b.rows.begin(), b.rows.end(), [&](const LeaderboardRow& old) {
      return old.kind == "measured" && old.method == r.method;
    });
    if (first != b.rows.end()) {
      *first = r;
      const size_t keep = static_cast<size_t>(first - b.rows.begin());
      std::vector<LeaderboardRow> rows;
      for (size_t i = 0; i < b.rows.size(); ++i)
        if (i == keep || !(b.rows[i].kind == "measured" && b.rows[i].method == r.method))
          rows.push_back(b.rows[i]);
      b.rows = std::move(rows);
      return;
    }
  }
  for (auto& old : b.rows)
    if (old.kind == "measured" && old.method == r.method && old.dataset == r.dataset) {
      old = r;
      return;
    }
  b.rows.push_back(r);
}

namespace {
// The columns a view shows; InputError for a name the board does not have.
std::vector<std::string> shown_columns(const Leaderboard& b, const LeaderboardView& v) {
  if (v.columns.empty()) return b.columns;
  for (const auto& c : v.columns)
    if (std::find(b.columns.begin(), b.columns.end(), c) == b.columns.end())
      throw InputError("command line", "--columns",
                       "'" + c + "' is not a column of board " + b.board);
  return v.columns;
}
}  // namespace

std::string leaderboard_markdown(const Leaderboard& b, const LeaderboardView& v) {
  const std::vector<std::string> columns = shown_columns(b, v);
  if (!v.sort_metric.empty() &&
      std::find(b.columns.begin(), b.columns.end(), v.sort_metric) == b.columns.end())
    throw InputError("command line", "--sort",
                     "'" + v.sort_metric + "' is not a column of board " + b.board);
  std::ostringstream out;
  auto measured_rows = [&]() {
    std::vector<const LeaderboardRow*> rows;
    for (const LeaderboardRow* r : ordered(b, "measured", v.sort_metric))
      if (v.dataset.empty() || r->dataset == v.dataset) rows.push_back(r);
    return rows;
  };
  if (v.table_only) {
    out << "| Method | Source |";
    for (const auto& c : columns) out << " " << c << " |";
    out << "\n|---|---|";
    for (size_t i = 0; i < columns.size(); ++i) out << "---:|";
    out << "\n";
    std::vector<const LeaderboardRow*> rows = ordered(b, "paper", v.sort_metric);
    for (const LeaderboardRow* r : measured_rows()) rows.push_back(r);
    for (const LeaderboardRow* r : rows) {
      out << "| " << md_escape(r->method) << " | " << md_escape(r->source) << " |";
      for (const auto& c : columns) out << " " << cell(*r, c) << " |";
      out << "\n";
    }
    return out.str();
  }
  out << "# " << b.title << "\n\n";
  if (!b.note.empty()) out << b.note << "\n\n";
  if (!v.sort_metric.empty())
    out << "Sorted by " << v.sort_metric
        << (lower_is_better(v.sort_metric) ? " (lower is better)" : " (higher is better)")
        << ".\n\n";
  auto table = [&](const std::string& kind, const std::string& heading) {
    const auto rows = kind == "measured" ? measured_rows() : ordered(b, kind, v.sort_metric);
    out << "## " << heading << "\n\n";
    if (rows.empty()) {
      out << "(none yet)\n\n";
      return;
    }
    out << "| Method | Source |";
    for (const auto& c : columns) out << " " << c << " |";
    out << "\n|---|---|";
    for (size_t i = 0; i < columns.size(); ++i) out << "---:|";
    out << "\n";
    for (const LeaderboardRow* r : rows) {
      out << "| " << md_escape(r->method) << " | " << md_escape(r->source) << " |";
      for (const auto& c : columns) out << " " << cell(*r, c) << " |";
      out << "\n";
    }
    out << "\n";
    if (kind == "measured" && v.commands)
      for (const LeaderboardRow* r : rows)
        if (!r->command.empty())
          out << "- " << md_escape(r->method) << ": `" << r->command << "`\n";
    out << "\n";
  };
  table("paper", "Paper (original CSRD data, as printed; not measured by csrd)");
  table("measured", "Measured by csrd");
  return out.str();
}

std::string leaderboard_csv(const Leaderboard& b, const LeaderboardView& v) {
  const std::vector<std::string> columns = shown_columns(b, v);
  std::ostringstream out;
  out << "kind,method,source,dataset";
  for (const auto& c : columns) out << "," << c;
  out << ",command\n";
  for (const std::string kind : {"paper", "measured"})
    for (const LeaderboardRow* r : ordered(b, kind, v.sort_metric)) {
      out << r->kind << "," << csv_escape(r->method) << "," << csv_escape(r->source) << ","
          << csv_escape(r->dataset);
      for (const auto& c : columns) {
        auto it = r->metrics.find(c);
        out << ","
            << (it == r->metrics.end() || !std::isfinite(it->second) ? ""
                                                                     : format_value(it->second));
      }
      out << "," << csv_escape(r->command) << "\n";
    }
  return out.str();
}

std::string leaderboard_console(const Leaderboard& b, size_t width) {
  static const std::vector<std::string> headline = {
      "Cam.Pos.Avg", "Cam.Ori.Avg", "Cam.Pos@1", "Cam.Ori@10", "Sub.Pos.Avg",
      "Sub.Ori.Avg", "F1",          "Sub.Pos@1", "Precision",  "Recall"};
  constexpr size_t kName = 30, kColumn = 12;
  std::vector<std::string> columns;
  size_t used = kName;
  for (const std::string& c : headline) {
    if (std::find(b.columns.begin(), b.columns.end(), c) == b.columns.end()) continue;
    if (used + kColumn > width) break;
    columns.push_back(c);
    used += kColumn;
  }
  auto name = [&](const std::string& m) {
    return m.size() <= kName - 2 ? m : m.substr(0, kName - 5) + "...";
  };
  std::ostringstream out;
  auto line = [&](const std::string& first, const std::vector<std::string>& cells) {
    std::string row = first + std::string(kName - std::min(kName, first.size()), ' ');
    for (const std::string& c : cells)
      row += std::string(kColumn - std::min(kColumn, c.size()), ' ') + c;
    while (!row.empty() && row.back() == ' ') row.pop_back();
    out << row << "\n";
  };
  line("", columns);
  for (const std::string kind : {"paper", "measured"}) {
    const auto rows = ordered(b, kind, "");
    if (rows.empty()) continue;
    out << (kind == "paper" ? "paper (original CSRD data, as printed)\n" : "measured by csrd\n");
    for (const LeaderboardRow* r : rows) {
      std::vector<std::string> cells;
      for (const std::string& c : columns) cells.push_back(cell(*r, c));
      line("  " + name(r->method), cells);
    }
  }
  return out.str();
}

std::string paste_leaderboards(const std::string& text, const std::string& file,
                               const std::function<Leaderboard(const std::string&)>& load) {
  return paste_generated_blocks(text, file, "csrd leaderboard", [&](const std::string& header) {
    std::istringstream args(header);
    std::string board, flag, value;
    LeaderboardView view;
    view.table_only = true;
    while (args >> flag) {
      if (!(args >> value)) throw InputError(file, flag, "missing value in block header");
      if (flag == "--board") {
        board = value;
      } else if (flag == "--columns") {
        std::stringstream list(value);
        for (std::string c; std::getline(list, c, ',');) view.columns.push_back(c);
      } else if (flag == "--dataset") {
        view.dataset = value;
      } else if (flag == "--sort") {
        view.sort_metric = value;
      } else {
        throw InputError(file, flag,
                         "unknown option in block header (--board, --columns, "
                         "--dataset, --sort)");
      }
    }
    if (board.empty()) throw InputError(file, "--board", "missing in block header");
    return leaderboard_markdown(load(board), view);
  });
}

}  // namespace csrd
