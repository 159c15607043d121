#include "core/cache_dir.h"

#include <cstdlib>

namespace csrd {

std::filesystem::path default_cache_dir() {
  if (const char* d = std::getenv("CSRD_CACHE_DIR"); d && *d) return d;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x)
    return std::filesystem::path(x) / "csrd";
  if (const char* h = std::getenv("HOME"); h && *h)
    return std::filesystem::path(h) / ".cache" / "csrd";
  return ".csrd-cache";
}

}  // namespace csrd
