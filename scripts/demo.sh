#!/usr/bin/env bash
# The main job: build csrd (installing what it needs), generate a small CSRD-II-style
# dataset with images, simulate a pose detector on it, register it with the bundled
# paper method (bevsee) and score the result.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
csrd="${CSRD_BUILD_DIR:-$root/build}/csrd"
out="${1:-$root/out/demo}"
"$csrd" generate --preset csrd2 --frames 20 --out "$out" --overwrite
"$csrd" detect --dataset "$out" --model pifpaf --out "$out/detections.jsonl"
"$csrd" register --dataset "$out" --detections "$out/detections.jsonl" --method bevsee \
  --out "$out/predictions_bevsee.json"
"$csrd" eval --dataset "$out" --detections "$out/detections.jsonl" \
  --pred "$out/predictions_bevsee.json" --out "$out/eval_bevsee"
echo "dataset: $out (images in $out/images, annotations in $out/frames)"
echo "metrics: $out/eval_bevsee/metrics.json"
