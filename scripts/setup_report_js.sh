#!/usr/bin/env bash
# Installs the plotting libraries that `csrd bench` inlines into report.html (Vega, Vega-Lite
# and vega-embed, pinned by suite/report_js/package-lock.json) outside the repository, with
# Node.js and npm from Debian (apt-get) when they are missing. scripts/setup.sh runs it.
#
#   scripts/setup_report_js.sh [DIR]
#
# DIR defaults to $CSRD_REPORT_JS_DIR, else <cache>/report_js with <cache> = $CSRD_CACHE_DIR,
# $XDG_CACHE_HOME/csrd or ~/.cache/csrd (csrd looks there too). Running it
# again reinstalls only when the lock file changed.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cache="${CSRD_CACHE_DIR:-${XDG_CACHE_HOME:+$XDG_CACHE_HOME/csrd}}"
cache="${cache:-$HOME/.cache/csrd}"
dir="$(realpath -m "${1:-${CSRD_REPORT_JS_DIR:-$cache/report_js}}")"

if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  sudo=""
  [[ $(id -u) == 0 ]] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq nodejs npm >/dev/null
fi

mkdir -p "$dir"
cp "$root/suite/report_js/package.json" "$root/suite/report_js/package-lock.json" "$dir/"
if ! cmp -s "$dir/package-lock.json" "$dir/node_modules/.package-lock.json.csrd" 2>/dev/null; then
  if ! (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error); then
    echo "setup_report_js: npm ci failed in $dir (is the npm registry reachable?)" >&2
    exit 1
  fi
  cp "$dir/package-lock.json" "$dir/node_modules/.package-lock.json.csrd"
fi
for f in vega/build/vega.min.js vega-lite/build/vega-lite.min.js vega-embed/build/vega-embed.min.js; do
  [[ -s "$dir/node_modules/$f" ]] || { echo "setup_report_js: $dir/node_modules/$f is missing" >&2; exit 1; }
done
echo "report scripts: $dir"
