#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ with clang (ASan + UBSan) into build-fuzz/ and
# runs each for a fixed number of executions, seeded by fuzz/make_seeds.py (the
# bad-input corpus of tests/bad_inputs/ and valid files).
# Fails on the first crash, leak, sanitizer report or uncaught exception.
#   scripts/fuzz.sh [EXECUTIONS]   (default 1000000 per target)
#   FUZZ_TARGETS="detections predictions" scripts/fuzz.sh 10000   (a subset)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
runs="${1:-1000000}"
build_dir="${CSRD_FUZZ_BUILD_DIR:-$root/build-fuzz}"
jobs="${CSRD_JOBS:-2}"

packages=(clang-14 libclang-rt-14-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

CC=clang-14 CXX=clang++-14 cmake -S "$root" -B "$build_dir" -G Ninja -DCSRD_FUZZ=ON \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$build_dir" --target fuzz_all --parallel "$jobs"

targets="${FUZZ_TARGETS:-scene_config gltf_human detections detection_ids predictions frame_annotation dataset_manifest leaderboard detections_import registration_params loconet baseline}"
# Leaks are bugs too; the parsers allocate nothing that outlives a call.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
log_dir="$build_dir/logs"
mkdir -p "$log_dir"
python3 "$root/fuzz/make_seeds.py" "$build_dir/seeds" >/dev/null
printf '%-20s %12s %10s %8s\n' target executions seconds corpus
for t in $targets; do
  work="$build_dir/corpus/$t"  # grows with what libFuzzer finds; the seeds stay as made
  mkdir -p "$work"
  start=$(date +%s)
  if ! "$build_dir/fuzz/fuzz_$t" -runs="$runs" -max_len=65536 -timeout=10 -rss_limit_mb=2048 \
      -dict="$root/fuzz/json.dict" -artifact_prefix="$log_dir/$t-" \
      "$work" "$build_dir/seeds/$t" >"$log_dir/$t.log" 2>&1; then
    echo "fuzz_$t FAILED; the end of $log_dir/$t.log:" >&2
    tail -40 "$log_dir/$t.log" >&2
    exit 1
  fi
  done_runs=$(grep -oE 'Done [0-9]+ runs' "$log_dir/$t.log" | grep -oE '[0-9]+' || echo "?")
  printf '%-20s %12s %10s %8s\n' "$t" "$done_runs" "$(($(date +%s) - start))" \
    "$(find "$work" -type f | wc -l)"
done
