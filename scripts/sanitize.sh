#!/usr/bin/env bash
# Builds the whole project and test suite with AddressSanitizer + UndefinedBehaviorSanitizer
# (gcc, RelWithDebInfo) into build-asan/ and runs ctest there; fails on any test failure or
# sanitizer report (UBSan does not recover: a report aborts the test).
#   scripts/sanitize.sh            (CSRD_ASAN_BUILD_DIR, CSRD_JOBS override the defaults)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${CSRD_ASAN_BUILD_DIR:-$root/build-asan}"
jobs="${CSRD_JOBS:-$(nproc)}"
# The libraries are the product's (scripts/setup.sh installs them); the sanitizers come
# with gcc (libasan, libubsan).
dpkg-query -W -f='${Status}' libembree-dev 2>/dev/null | grep -q "install ok installed" ||
  { echo "sanitize.sh: run scripts/setup.sh first (installs csrd's packages)" >&2; exit 1; }

start=$(date +%s)
cmake -S "$root" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" >/dev/null
cmake --build "$build_dir" --parallel "$jobs"
built=$(date +%s)

# Leak checking stays on; halt_on_error + abort_on_error: any report fails the test.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:halt_on_error=1:abort_on_error=1:strict_string_checks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
ctest --test-dir "$build_dir" --output-on-failure --parallel "$jobs" --timeout 1800
end=$(date +%s)
echo "sanitize.sh: build $((built - start)) s, tests $((end - built)) s, total $((end - start)) s"
