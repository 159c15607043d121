#!/usr/bin/env bash
# Installs what training the re-id network needs (scripts/train_reid.py): Debian's
# python3-torch, python3-numpy and python3-opencv. csrd itself runs the trained network
# through OpenCV DNN and needs none of them. Idempotent, quiet when all are present.
set -euo pipefail
packages=(python3 python3-torch python3-numpy python3-opencv)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "csrd setup_reid: installing ${missing[*]}"
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
