#!/usr/bin/env bash
# End to end, outside CI: installs the real detector if needed, generates one csrd2 test
# frame (two first-person images), runs `csrd detect --model real` on it twice (the second
# run is served from the cache and must give the same bytes), and prints its statistics
# beside the simulated pifpaf model's.
#
#   scripts/real_detector_e2e.sh [WORK_DIR]      (default out/real_detector_e2e)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
csrd="${CSRD_BUILD_DIR:-$root/build}/csrd"
work="$(realpath -m "${1:-$root/out/real_detector_e2e}")"
"$root/scripts/setup_real_detector.sh"
rm -rf "$work"
mkdir -p "$work"
"$csrd" generate --preset csrd2 --frame-range 1000:1001 --out "$work/dataset" >/dev/null
"$csrd" detect --dataset "$work/dataset" --model real --cache "$work/cache" \
  --out "$work/real.jsonl"
"$csrd" detect --dataset "$work/dataset" --model real --cache "$work/cache" \
  --out "$work/real_again.jsonl" >/dev/null
cmp "$work/real.jsonl" "$work/real_again.jsonl"
"$csrd" detect --dataset "$work/dataset" --model pifpaf --out "$work/pifpaf.jsonl"
echo "real_detector_e2e: ok ($work)"
