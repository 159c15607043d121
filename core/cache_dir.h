// Where csrd keeps what it can recompute (bench stages, real-detector outputs and install).
#pragma once

#include <filesystem>

namespace csrd {

// $CSRD_CACHE_DIR, else $XDG_CACHE_HOME/csrd, else ~/.cache/csrd, else ./.csrd-cache.
std::filesystem::path default_cache_dir();

}  // namespace csrd
