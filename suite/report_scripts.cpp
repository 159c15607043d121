#include "suite/report_scripts.h"

#include <cstdlib>

#include "core/cache_dir.h"
#include "core/error.h"
#include "core/json_io.h"

namespace csrd {
namespace fs = std::filesystem;

fs::path report_scripts_dir() {
  if (const char* env = std::getenv("CSRD_REPORT_JS_DIR"); env && *env) return env;
  return default_cache_dir() / "report_js";
}

std::optional<ReportScripts> read_report_scripts() {
  ReportScripts s;
  s.dir = report_scripts_dir();
  const fs::path modules = s.dir / "node_modules";
  struct Library {
    const char* package;
    const char* build;
    std::string* text;
  };
  const Library libraries[] = {{"vega", "vega.min.js", &s.vega},
                               {"vega-lite", "vega-lite.min.js", &s.vega_lite},
                               {"vega-embed", "vega-embed.min.js", &s.vega_embed}};
  for (const Library& l : libraries) {
    const fs::path script = modules / l.package / "build" / l.build;
    const fs::path package = modules / l.package / "package.json";
    std::error_code ec;
    if (!fs::is_regular_file(script, ec) || !fs::is_regular_file(package, ec)) return std::nullopt;
    *l.text = read_file_bytes(script);
    // Inlined in a <script> element, which the first "</script" would end.
    for (size_t at; (at = l.text->find("</script")) != std::string::npos;)
      l.text->replace(at, 2, "<\\/");
    const Json p = read_json_file(package);
    s.versions += (s.versions.empty() ? "" : ", ") + std::string(l.package) + " " +
                  p.value("version", std::string("?"));
  }
  return s;
}

}  // namespace csrd
