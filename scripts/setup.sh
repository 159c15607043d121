#!/usr/bin/env bash
# Installs the Debian packages csrd needs (idempotent, quiet when all are present) and the
# report's plotting libraries (scripts/setup_report_js.sh), and builds csrd in Release into
# build/. Used by scripts/demo.sh and scripts/test.sh.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${CSRD_BUILD_DIR:-$root/build}"

packages=(
  cmake g++ ninja-build pkg-config
  libembree-dev libtinygltf-dev
  libopenimageio-dev openimageio-tools libopencv-dev
  libeigen3-dev nlohmann-json3-dev libcli11-dev
  libtbb-dev libssl-dev libsleef-dev
  libgtest-dev libgmock-dev libbenchmark-dev
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "csrd setup: installing ${missing[*]}"
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# The plotting libraries report.html inlines (npm, pinned by suite/report_js/package-lock.json).
"$root/scripts/setup_report_js.sh" >/dev/null

cmake -S "$root" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build_dir" --parallel "$(nproc)" | grep -vE '^\[[0-9]+/[0-9]+\] (Building|Linking)' || true
test "${PIPESTATUS[0]}" -eq 0
