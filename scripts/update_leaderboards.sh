#!/usr/bin/env bash
# After scripts/remeasure.sh WORK_DIR: replaces the committed boards' measured rows with the
# benches' (eval/leaderboards/csrd2.json and csrd5.json: full test splits; csrd2_seed31.json and
# csrd5_seed41.json: the second seeds; *_real.json: the same methods on a real detector's
# detections), each method's row superseding its rows on older datasets, then re-pastes the
# generated tables of README.md and pipeline/README.md.
#
#   scripts/update_leaderboards.sh [WORK_DIR]      (default out/remeasure)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
csrd="${CSRD_BUILD_DIR:-$root/build}/csrd"
work="$(realpath -m "${1:-$root/out/remeasure}")"
for pair in csrd2:csrd2_test csrd5:csrd5_test csrd2_seed31:csrd2_seed31 csrd5_seed41:csrd5_seed41 \
  csrd2_real:real_csrd2_test200 csrd5_real:real_csrd5_test100 \
  csrd2_seed31_real:real_csrd2_seed31 csrd5_seed41_real:real_csrd5_seed41; do
  board="${pair%%:*}"
  bench="$work/bench_${pair#*:}"
  [[ -d "$bench/methods" ]] || { echo "no $bench/methods: run scripts/remeasure.sh" >&2; exit 1; }
  for metrics in "$bench"/methods/*/metrics.json; do
    method="$(basename "$(dirname "$metrics")")"
    "$csrd" leaderboard --board "$board" --add "$metrics" --name "$method" --supersede >/dev/null
  done
  echo "$board: $(ls "$bench"/methods | wc -l) methods from $bench"
done
for doc in README.md pipeline/README.md; do
  "$csrd" leaderboard --paste-into "$root/$doc"
done
