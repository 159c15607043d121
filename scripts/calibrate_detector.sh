#!/usr/bin/env bash
# Makes the shipped `movenet` detector model (assets/models/detector_movenet.json) and checks
# it on frames it was not fitted on:
#   1. renders 150 csrd2 train frames and 40 frames of csrd5 seed 43 (a seed used for nothing
#      else), and the leaderboards' second seeds (csrd2 seed 31 frames 1000-1099, csrd5
#      seed 41 frames 0-49);
#   2. runs the real detector (CenterNet + MoveNet Thunder, scripts/setup_real_detector.sh)
#      on all four;
#   3. fits the simulation on the first two (csrd calibrate-detector);
#   4. simulates the second seeds with the fit and prints its statistics beside the real
#      detector's (csrd stats --against).
#
#   scripts/calibrate_detector.sh [WORK_DIR]   (default out/calibrate; about 50 min on 2 cores)
#
# Stages whose output exists are skipped, so an interrupted run resumes.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
csrd="${CSRD_BUILD_DIR:-$root/build}/csrd"
work="$(realpath -m "${1:-$root/out/calibrate}")"
mkdir -p "$work/logs"
"$root/scripts/setup_real_detector.sh" >"$work/logs/setup_real_detector.log"

# shellcheck source=scripts/stages.sh
source "$root/scripts/stages.sh"
gen() { rm -rf "$1" && "$csrd" generate --out "$@"; }
real() { "$csrd" detect --dataset "$1" --model real --out "$work/$(basename "$1").real.jsonl"; }

stage c2_train150 gen "$work/c2_train150" --preset csrd2 --frame-range 0:150
stage c5_seed43_train gen "$work/c5_seed43_train" --preset csrd5 --seed 43 --frame-range 0:40
stage csrd2_seed31 gen "$work/csrd2_seed31" --preset csrd2 --seed 31 --frame-range 1000:1100
stage csrd5_seed41 gen "$work/csrd5_seed41" --preset csrd5 --seed 41 --frame-range 0:50
for d in c2_train150 c5_seed43_train csrd2_seed31 csrd5_seed41; do
  stage "${d}_real" real "$work/$d"
done
stage calibrate "$csrd" calibrate-detector \
  --dataset "$work/c2_train150" --detections "$work/c2_train150.real.jsonl" \
  --dataset "$work/c5_seed43_train" --detections "$work/c5_seed43_train.real.jsonl" \
  --out "$root/assets/models/detector_movenet.json"
cat "$work/logs/calibrate.log"
for d in csrd2_seed31 csrd5_seed41; do
  "$csrd" detect --dataset "$work/$d" --model movenet --out "$work/$d.movenet.jsonl" >/dev/null
  echo "== $d: simulated movenet (left) against the real detector (right), not fitted on"
  "$csrd" stats "$work/$d" --detections "$work/$d.movenet.jsonl" --against "$work/$d.real.jsonl"
done
