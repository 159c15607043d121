// Leaderboards (eval/README.md): rows of method results beside the paper's published
// numbers. Paper rows (kind "paper") come from the reference numbers and were measured
// on the original CSRD data (Unity/PersonX); measured rows (kind "measured") were made
// by `csrd eval` on a csrd dataset and name it and the command. The two are always
// shown apart, never ranked together.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/json_io.h"

namespace csrd {

struct LeaderboardRow {
  std::string kind;  // "paper" or "measured"
  std::string method;
  std::string source;   // "paper Table 1, Table 2, original CSRD" / "measured on <dataset id>"
  std::string dataset;  // "original CSRD-II (Unity/PersonX)" / the dataset id
  std::string command;  // measured rows: how the numbers were made
  std::map<std::string, double> metrics;  // NaN = not reported
};

struct Leaderboard {
  std::string board;  // "csrd2", "csrd5"
  std::string title;
  std::string note;
  std::vector<std::string> columns;  // metrics shown, in order
  std::vector<LeaderboardRow> rows;
};

Json to_json(const Leaderboard& board);
Leaderboard leaderboard_from_json(const Json& json, const std::string& file);
Leaderboard read_leaderboard(const std::filesystem::path& path);
void write_leaderboard(const std::filesystem::path& path, const Leaderboard& board);

// A bare name ("csrd2", "csrd5", "csrd2_seed31": no '/' or '.') -> the committed file under
// eval/leaderboards (or $CSRD_DATA_DIR/eval/leaderboards); anything else is a path.
std::filesystem::path leaderboard_path(const std::string& board_or_file);

// Builds a board's paper rows from the reference numbers (paper-results.json layout):
// csrd2 = Tables 1-3 (rows of the same method merged), csrd5 = Table 4.
Leaderboard leaderboard_from_paper_results(const Json& reference, const std::string& board);

// Adds (or replaces: same method and dataset) the measured row of a metrics.json. With
// `supersede`, it also removes the method's measured rows on other datasets (a re-measure
// after the data changed).
void add_measured_row(Leaderboard& board, const Json& metrics_json, const std::string& name,
                      const std::string& command, const std::string& metrics_file,
                      bool supersede = false);

struct LeaderboardView {
  std::string sort_metric;           // empty: file order
  std::vector<std::string> columns;  // metrics shown; empty: every column of the board
  bool commands = true;              // list each measured row's command under the table
  // One table (paper rows, then measured rows) without title, note or headings: what
  // documents paste.
  bool table_only = false;
  std::string dataset;  // measured rows of this dataset only; empty: all
};
std::string leaderboard_markdown(const Leaderboard& board, const LeaderboardView& view);
std::string leaderboard_csv(const Leaderboard& board, const LeaderboardView& view);

// A plain-text table for a terminal: the board's headline columns (camera, subject and
// association metrics, in that order) that fit `width` characters, paper rows then measured
// rows, long method names shortened. The files keep every column.
std::string leaderboard_console(const Leaderboard& board, size_t width = 120);

// Rewrites every generated block of a document:
//   <!-- csrd leaderboard --board B [--columns A,B] [--dataset ID] [--sort M] -->
//   ...table...
//   <!-- end csrd leaderboard -->
// with the table-only Markdown of that board (read with `load`). `file` names errors.
std::string paste_leaderboards(const std::string& text, const std::string& file,
                               const std::function<Leaderboard(const std::string&)>& load);

}  // namespace csrd
