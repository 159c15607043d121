#!/usr/bin/env bash
# Speed benchmarks of every stage on the same frames (benchmarks/, target csrd_speed):
# builds csrd (installing what it needs), runs csrd_speed, writes <OUT>/speed.json
# (Google Benchmark JSON) and prints the Markdown tables with the machine they ran on.
#   scripts/speed.sh [OUT]            (default out/speed)
# Extra csrd_speed / Google Benchmark flags go in CSRD_SPEED_ARGS, e.g.
#   CSRD_SPEED_ARGS="--benchmark_filter=render/ --set image.width=512 --set image.height=384"
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
speed="${CSRD_BUILD_DIR:-$root/build}/benchmarks/csrd_speed"
out="${1:-$root/out/speed}"
mkdir -p "$out"
# shellcheck disable=SC2086
"$speed" --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
  --benchmark_out="$out/speed.json" --benchmark_out_format=json ${CSRD_SPEED_ARGS:-} >&2
"$speed" --markdown "$out/speed.json" | tee "$out/speed.md"
echo "results: $out/speed.json (tables: $out/speed.md)"
