#!/usr/bin/env bash
# Builds csrd (installing what it needs) and runs the whole test suite.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# Test-only package: headless Chromium runs report.html's script (tests/suite/report_in_browser.sh).
if ! dpkg-query -W -f='${Status}' chromium 2>/dev/null | grep -q "install ok installed"; then
  echo "csrd test: installing chromium (the report's browser test)"
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends chromium >/dev/null
fi
# Test-only packages: Debian's PyTorch for the re-id training test (tests/pipeline/train_reid_quick.sh).
"$root/scripts/setup_reid.sh"
"$root/scripts/setup.sh"
ctest --test-dir "${CSRD_BUILD_DIR:-$root/build}" --output-on-failure --timeout 900 -j "$(nproc)"
