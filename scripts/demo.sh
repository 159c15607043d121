#!/usr/bin/env bash
# The main job: build csrd (installing what it needs), then generate a small CSRD-II-style dataset.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
out="${1:-$root/out/demo}"
"${CSRD_BUILD_DIR:-$root/build}/csrd" generate --preset csrd2 --frames 20 --out "$out" --overwrite
