#!/usr/bin/env bash
# The re-id and facing chain from crops to a registration, with networks trained here: a
# small dataset, its crops (csrd crops), two quick trainings of each network with the same
# seed (they must write the same ONNX bytes; the scripts themselves fail when OpenCV DNN and
# torch disagree) and a third stopped after one epoch and continued from its checkpoint (the
# same bytes again), a half-width network distilled from the first one (twice, the same bytes),
# then csrd tune names both networks in a parameters file and csrd register runs bevsee and
# bevsee-facing with them.
#   train_reid_quick.sh CSRD_BINARY PYTHON3 SCRIPT WORK_DIR
set -euo pipefail
csrd="$1" python="$2" script="$3" work="$4"
rm -rf "$work"
mkdir -p "$work"
fail() { echo "train_reid_quick: $*" >&2; exit 1; }
run() { "$@" >>"$work/log" 2>&1 || { tail -20 "$work/log"; fail "failed: $*"; }; }

run "$csrd" generate --preset csrd2 --set splits.train=8 --set splits.test=0 --set image.width=512 \
  --set image.height=384 --set image.samples_per_pixel=1 --out "$work/data"
run "$csrd" detect --dataset "$work/data" --out "$work/data/detections.jsonl"
run "$csrd" crops --dataset "$work/data" --out "$work/crops"
crops=$("$python" -c "import json,sys; print(len(json.load(open(sys.argv[1]))['crops']))" "$work/crops/crops.json")
((crops >= 50)) || fail "expected >= 50 crops of 8 frames, got $crops"
# Every crop carries its facing label; people face every way, so both sides and the back show.
"$python" - "$work/crops/crops.json" <<'PY' || fail "facing_deg labels missing or implausible"
import json, sys
f = [c["facing_deg"] for c in json.load(open(sys.argv[1]))["crops"]]
assert all(-180 < a <= 180 for a in f), "outside (-180, 180]"
assert min(f) < -90 and max(f) > 90 and any(abs(a) < 45 for a in f), (min(f), max(f))
PY

run "$python" "$script" --crops "$work/crops" --quick --threads 1 --out "$work/a/reid.onnx" --fixture "$work/a/fixture"
run "$python" "$script" --crops "$work/crops" --quick --threads 1 --out "$work/b/reid.onnx"
cmp -s "$work/a/reid.onnx" "$work/b/reid.onnx" || fail "two quick trainings with one seed wrote different ONNX files"
grep -q '"quick": true' "$work/a/reid.json" || fail "the card does not record quick mode"
# An interrupted training continues from its checkpoint to the same bytes; a checkpoint of
# other settings is refused, naming the file.
partial() {
  set +e
  "$python" "$@" --stop-after-epoch 1 >>"$work/log" 2>&1
  local status=$?
  set -e
  ((status == 3)) || fail "a training stopped after epoch 1 exited $status, expected 3: $*"
}
partial "$script" --crops "$work/crops" --quick --threads 1 --out "$work/c/reid.onnx" \
  --checkpoint "$work/c/reid.ckpt"
[[ -e "$work/c/reid.ckpt" && ! -e "$work/c/reid.onnx" ]] || fail "a stopped training left no checkpoint or wrote a network"
set +e
"$python" "$script" --crops "$work/crops" --quick --threads 1 --seed 7 --out "$work/c/reid.onnx" \
  --checkpoint "$work/c/reid.ckpt" >"$work/other.log" 2>&1
status=$?
set -e
((status != 0)) && grep -q "reid.ckpt is the checkpoint of another training" "$work/other.log" ||
  fail "a checkpoint of another seed was not refused by name"
run "$python" "$script" --crops "$work/crops" --quick --threads 1 --out "$work/c/reid.onnx" \
  --checkpoint "$work/c/reid.ckpt"
grep -q "train_reid: continuing from $work/c/reid.ckpt after epoch 1" "$work/log" ||
  fail "the second run did not continue from the checkpoint"
cmp -s "$work/a/reid.onnx" "$work/c/reid.onnx" || fail "a resumed training wrote other bytes than an uninterrupted one"
[[ ! -e "$work/c/reid.ckpt" ]] || fail "the checkpoint outlived the finished training"
# Distillation: a half-width network learns the first one's embeddings. The card names the
# teacher by its SHA-256, the loss shows in the history, and the run is as reproducible as
# any other (the teacher's targets come from OpenCV DNN, computed once).
for d in d e; do
  run "$python" "$script" --crops "$work/crops" --quick --threads 1 --widths 12,16,32,64 \
    --teacher "$work/a/reid.onnx" --out "$work/$d/reid.onnx"
done
cmp -s "$work/d/reid.onnx" "$work/e/reid.onnx" || fail "two distilled trainings with one seed wrote different ONNX files"
"$python" - "$work/d/reid.json" "$work/a/reid.onnx" <<'PY' || fail "the distilled network's card does not record its teacher"
import hashlib, json, sys
card = json.load(open(sys.argv[1]))
assert card["teacher"]["onnx_sha256"] == hashlib.sha256(open(sys.argv[2], "rb").read()).hexdigest()
assert card["widths"] == [12, 16, 32, 64]
assert all(row["distill"] > 0 for row in card["training"]["history"])
assert "distillation" in card["training"]["losses"]
PY

facing_script="$(dirname "$script")/train_facing.py"
run "$python" "$facing_script" --crops "$work/crops" --quick --threads 1 --out "$work/a/facing.onnx"
run "$python" "$facing_script" --crops "$work/crops" --quick --threads 1 --out "$work/b/facing.onnx"
cmp -s "$work/a/facing.onnx" "$work/b/facing.onnx" || fail "two quick facing trainings with one seed wrote different ONNX files"
partial "$facing_script" --crops "$work/crops" --quick --threads 1 --out "$work/c/facing.onnx" \
  --checkpoint "$work/c/facing.ckpt"
run "$python" "$facing_script" --crops "$work/crops" --quick --threads 1 --out "$work/c/facing.onnx" \
  --checkpoint "$work/c/facing.ckpt"
grep -q "train_facing: continuing from $work/c/facing.ckpt after epoch 1" "$work/log" ||
  fail "the second facing run did not continue from the checkpoint"
cmp -s "$work/a/facing.onnx" "$work/c/facing.onnx" || fail "a resumed facing training wrote other bytes"
grep -q '"format": "csrd-facing-card 1"' "$work/a/facing.json" || fail "no facing card"

run "$csrd" tune --dataset "$work/data" --detections "$work/data/detections.jsonl" --no-selfsup \
  --no-reid --cnn-network "$work/a/reid.onnx" --facing-network "$work/a/facing.onnx" \
  --out "$work/a/params.json"
grep -q '"network": "reid.onnx"' "$work/a/params.json" || fail "the parameters do not name the network"
grep -q '"network": "facing.onnx"' "$work/a/params.json" || fail "the parameters do not name the facing network"
# A facing network elsewhere than the parameters file cannot be named by its file name.
set +e
"$csrd" tune --dataset "$work/data" --detections "$work/data/detections.jsonl" --no-selfsup --no-reid \
  --cnn-network "$work/a/reid.onnx" --facing-network "$work/b/facing.onnx" --out "$work/a/p2.json" \
  >"$work/misplaced.log" 2>&1
status=$?
set -e
((status == 2)) || fail "a misplaced --facing-network exited $status, expected 2"
grep -q -- "--facing-network" "$work/misplaced.log" || fail "the error does not name --facing-network"
[[ ! -e "$work/a/p2.json" ]] || fail "a parameters file was written despite the error"
run "$csrd" register --dataset "$work/data" --detections "$work/data/detections.jsonl" --split train \
  --method bevsee --params "$work/a/params.json" --out "$work/pred.json"
[[ -s "$work/pred.json" ]] || fail "no predictions"
run "$csrd" register --dataset "$work/data" --detections "$work/data/detections.jsonl" --split train \
  --method bevsee-facing --params "$work/a/params.json" --out "$work/pred_facing.json"
# The fused yaws differ from LocoNet's: the two runs' subjects must not all face alike.
"$python" - "$work/pred.json" "$work/pred_facing.json" <<'PY' || fail "bevsee-facing gave bevsee's yaws"
import json, sys
a, b = (json.load(open(p))["frames"] for p in sys.argv[1:])
ya = [s["yaw_deg"] for f in a for s in f["subjects"]]
yb = [s["yaw_deg"] for f in b for s in f["subjects"]]
assert ya and yb and ya != yb
PY
echo "train_reid_quick: $crops crops, identical ONNX from two runs of each network, bevsee and bevsee-facing ran with them"
