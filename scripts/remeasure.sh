#!/usr/bin/env bash
# Regenerates everything a generator change invalidates, in one run: the shipped models
# (LocoNet weights, the re-id networks, tuned registration parameters and re-id metric) and the
# measured leaderboard rows (full test splits of csrd2 and csrd5, plus a second seed of each).
#
#   scripts/remeasure.sh [WORK_DIR]      (default out/remeasure; several hours on 2 cores)
#
# Writes assets/models/loconet_csrd2.bin, reid_teacher_csrd2.onnx, reid_csrd2.onnx and
# facing_csrd2.onnx (+ their cards), registration_csrd2.json, tests/data/reid/ and
# tests/data/facing/ (the networks' test fixtures) and WORK_DIR/bench_*/ (leaderboard.md,
# report.html, methods/*/metrics.json; bench_real_*: on the real detector's detections). The
# data stages run in two lanes, one thread each; LocoNet trains beside the re-id networks;
# logs go to WORK_DIR/logs/. Stages whose output exists are skipped and the network trainings
# continue from their checkpoints, so an interrupted run resumes. `scripts/update_leaderboards.sh
# WORK_DIR` then replaces the boards' measured rows with these.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
csrd="${CSRD_BUILD_DIR:-$root/build}/csrd"
work="$(realpath -m "${1:-$root/out/remeasure}")"
mkdir -p "$work/logs"
models="$root/assets/models"

# shellcheck source=scripts/stages.sh
source "$root/scripts/stages.sh"
gen() { rm -rf "$1" && "$csrd" generate --threads 1 --out "$@"; }
# The default simulated detector (movenet, calibrated against the real one) for every training
# and tuning set, as the benches use it.
detect() { "$csrd" detect --dataset "$1" --out "$1/detections.jsonl"; }

# Lane 1: LocoNet's annotation-only train sets (seeds other than the preset's), then the
# tuning set (600 csrd2 train frames with images), then half of csrd5's test split.
lane1() {
  stage tr7 gen "$work/tr7" --preset csrd2 --no-images --set people.crowd_radius_m=0 \
    --set splits.train=12000 --set splits.test=0 --seed 7 --frame-range 0:6000
  stage tr8 gen "$work/tr8" --preset csrd2 --no-images --set splits.train=6000 \
    --set splits.test=0 --seed 8 --frame-range 0:4000
  stage tr7_detect detect "$work/tr7"
  stage tr8_detect detect "$work/tr8"
  stage c2_train600 gen "$work/c2_train600" --preset csrd2 --frame-range 0:600
  stage c2_train600_detect detect "$work/c2_train600"
  stage csrd5_shard1 gen "$work/csrd5_shard1" --preset csrd5 --shard 1/2
}

# Lane 2: csrd2's test split, the other half of csrd5's, the second seeds.
lane2() {
  stage csrd2_test gen "$work/csrd2_test" --preset csrd2 --frame-range 1000:2000
  stage csrd2_test_detect detect "$work/csrd2_test"
  stage csrd5_shard0 gen "$work/csrd5_shard0" --preset csrd5 --shard 0/2
  stage csrd2_seed31 gen "$work/csrd2_seed31" --preset csrd2 --seed 31 --frame-range 1000:1100
  # More people for the re-id network: other seeds' train splits (each its own ~630
  # identities; docs/reid.md).
  for seed in $reid_seeds; do
    stage "c2s${seed}_train300" gen "$work/c2s${seed}_train300" --preset csrd2 --seed "$seed" \
      --frame-range 0:300
    stage "c2s${seed}_train300_detect" detect "$work/c2s${seed}_train300"
  done
  stage csrd5_seed41 gen "$work/csrd5_seed41" --preset csrd5 --seed 41 --frame-range 0:50
}

# Seeds of the re-id network's extra crop sets (more people to learn from; docs/reid.md).
reid_seeds="11 12 13 14 15"

lane1 &
pid1=$!
lane2 &
pid2=$!
status=0
wait "$pid1" || status=1
wait "$pid2" || status=1
[[ $status == 0 ]] || exit 1

stage csrd5_merge "$csrd" merge "$work/csrd5_test" "$work/csrd5_shard0" "$work/csrd5_shard1"
# The re-id network (docs/reid.md): crops of the tuning set's train frames and of a second
# seed's (more people), then training on both cores; it writes the ONNX file, its card and
# the C++ tests' fixture.
"$root/scripts/setup_reid.sh"
python="${CSRD_PYTHON:-/usr/bin/python3}"
crop_args=()
for d in c2_train600 $(for seed in $reid_seeds; do echo "c2s${seed}_train300"; done); do
  stage "reid_crops_$d" bash -c "rm -rf '$work/reid_crops_$d' && '$csrd' crops --dataset '$work/$d' --out '$work/reid_crops_$d'"
  crop_args+=(--crops "$work/reid_crops_$d")
done
# LocoNet (csrd train, one core) trains beside the re-id network (two threads), the facing
# network (docs/reid.md; the same crops, their facing_deg labels) after it: two PyTorch
# trainings side by side oversubscribe two cores and each runs several times slower. Each
# is deterministic whatever else runs.
stage loconet "$csrd" train --dataset "$work/tr7" --detections "$work/tr7/detections.jsonl" \
  --dataset "$work/tr8" --detections "$work/tr8/detections.jsonl" --epochs 12 \
  --out "$models/loconet_csrd2.bin" &
loconet_pid=$!
# The shipped re-id network is half as wide as the default, for speed, and distilled from a
# network of the default widths trained first (docs/reid.md).
stage reid_teacher "$python" "$root/scripts/train_reid.py" "${crop_args[@]}" --epochs 50 \
  --out "$models/reid_teacher_csrd2.onnx" --checkpoint "$work/reid_teacher.ckpt" || status=1
[[ $status == 0 ]] && { stage reid_train "$python" "$root/scripts/train_reid.py" \
  "${crop_args[@]}" --epochs 50 --widths 12,16,32,64 \
  --teacher "$models/reid_teacher_csrd2.onnx" --out "$models/reid_csrd2.onnx" \
  --fixture "$root/tests/data/reid" --checkpoint "$work/reid_train.ckpt" || status=1; }
wait "$loconet_pid" || status=1
[[ $status == 0 ]] || exit 1
stage facing_train "$python" "$root/scripts/train_facing.py" "${crop_args[@]}" --epochs 20 \
  --out "$models/facing_csrd2.onnx" --fixture "$root/tests/data/facing" \
  --checkpoint "$work/facing_train.ckpt"
# Chosen on the train split only; the re-id metric's rank-1 on unseen people is reported on
# the test split's people (never used to choose anything).
stage tune "$csrd" tune --dataset "$work/c2_train600" \
  --detections "$work/c2_train600/detections.jsonl" --heldout-dataset "$work/csrd2_test" \
  --out "$models/registration_csrd2.json"
for d in csrd2_test csrd5_test csrd2_seed31 csrd5_seed41; do
  stage "bench_$d" "$csrd" bench --dataset "$work/$d" --out "$work/bench_$d" \
    --cache "$work/cache"
done
# The real detector's boards (docs/detections.md): 200 csrd2 and 100 csrd5 test frames (the
# same bytes as those frames of the full splits) and the second seeds.
"$root/scripts/setup_real_detector.sh" >"$work/logs/setup_real_detector.log"
stage csrd2_test200 gen "$work/csrd2_test200" --preset csrd2 --frame-range 1000:1200
stage csrd5_test100 gen "$work/csrd5_test100" --preset csrd5 --frame-range 0:100
for d in csrd2_test200 csrd5_test100 csrd2_seed31 csrd5_seed41; do
  stage "real_$d" "$csrd" bench --dataset "$work/$d" --detector real --out "$work/bench_real_$d" \
    --cache "$work/cache"
done
echo "done: $work/bench_*/leaderboard.md" >&2
