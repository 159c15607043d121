#!/usr/bin/env bash
# Commits a speed run into the docs: copies OUT/speed.json (from scripts/speed.sh OUT) to
# benchmarks/results/speed.json and re-pastes README.md's speed tables from it
# (`csrd_speed --paste-into`); the test speed_tables_current fails while they differ.
#
#   scripts/update_speed_table.sh [OUT]      (default out/speed)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
speed="${CSRD_BUILD_DIR:-$root/build}/benchmarks/csrd_speed"
out="$(realpath -m "${1:-$root/out/speed}")"
[[ -f "$out/speed.json" ]] || { echo "no $out/speed.json: run scripts/speed.sh $out" >&2; exit 1; }
mkdir -p "$root/benchmarks/results"
cp "$out/speed.json" "$root/benchmarks/results/speed.json"
"$speed" --paste-into "$root/README.md"
