#!/usr/bin/env bash
# Regression check: re-runs the committed baselines' benchmarks (baselines/*.json: csrd2
# and csrd5 presets, a few dozen seeded frames at 512x384) and fails (exit 1) with a table
# of the metrics that got worse beyond their tolerance. Extra arguments go to
# `csrd regress` (e.g. --update --reason "why").
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
csrd="${CSRD_BUILD_DIR:-$root/build}/csrd"
args=()
for b in "$root"/baselines/*.json; do args+=(--baseline "$b"); done
"$csrd" regress "${args[@]}" --out "${CSRD_REGRESS_OUT:-$root/out/regress}" "$@"
