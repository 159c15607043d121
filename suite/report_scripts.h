// The plotting libraries report.html inlines (Vega, Vega-Lite, vega-embed: npm packages
// pinned by suite/report_js/package-lock.json, installed by scripts/setup_report_js.sh), so
// the report's charts work offline from the one file.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace csrd {

// $CSRD_REPORT_JS_DIR, else <default_cache_dir()>/report_js.
std::filesystem::path report_scripts_dir();

struct ReportScripts {
  std::filesystem::path dir;
  std::string vega, vega_lite, vega_embed;  // the minified builds
  std::string versions;                     // "vega 6.4.0, vega-lite 6.5.0, vega-embed 7.5.0"
};

// Empty when they are not installed (a report without them keeps its tables and says how
// to install them).
std::optional<ReportScripts> read_report_scripts();

}  // namespace csrd
