#!/usr/bin/env bash
# Builds csrd (installing what it needs) and runs the whole test suite.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
ctest --test-dir "${CSRD_BUILD_DIR:-$root/build}" --output-on-failure --timeout 900 -j "$(nproc)"
