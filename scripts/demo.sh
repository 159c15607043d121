#!/usr/bin/env bash
# The main job: build csrd (installing what it needs), then one `csrd bench` run: generate
# a small CSRD-II-style dataset with images (30 test frames, 1024x768), simulate a pose
# detector on it, register it with every bundled method (the paper's BEVSee with its re-id
# network, its ablations and appearance variants, csrd's own methods, the oracle), score them
# and print the leaderboard beside the paper's numbers. The report folder holds report.html, leaderboard.md/.csv, metrics and
# figures. Re-running reuses the cached stages (~/.cache/csrd or $CSRD_CACHE_DIR).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
csrd="${CSRD_BUILD_DIR:-$root/build}/csrd"
out="${1:-$root/out/bench}"
"$csrd" bench --preset csrd2 --set splits.train=0 --set splits.test=30 --out "$out"
