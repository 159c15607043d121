#!/usr/bin/env bash
# Real ENOSPC: generates a small dataset onto a 300 KiB tmpfs (needs root for mount), shows
# the error, checks nothing looks complete, then resumes twice: on a copy in a roomier
# folder, and in place after growing the tmpfs; both must equal an uninterrupted run.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
csrd="${CSRD:-$root/build/csrd}"
work="$(mktemp -d /tmp/csrd_disk_full.XXXXXX)"
mnt="$work/tiny"
args=(--preset csrd2 --frames 6 --set image.width=64 --set image.height=48 --threads 1)
mkdir -p "$mnt"
mount -t tmpfs -o size=300k tmpfs "$mnt"
trap 'umount "$mnt" 2>/dev/null || true; rm -rf "$work"' EXIT

"$csrd" generate "${args[@]}" --out "$work/reference" >/dev/null
set +e
"$csrd" generate "${args[@]}" --out "$mnt/d"
rc=$?
set -e
echo "disk_full_test: generate on the full disk exited $rc"
[ "$rc" -ne 0 ]
[ ! -e "$mnt/d/dataset.json" ] || { echo "disk_full_test: dataset.json exists after ENOSPC" >&2; exit 1; }
if "$csrd" verify "$mnt/d"; then echo "disk_full_test: verify passed an unfinished dataset" >&2; exit 1; fi

cp -a "$mnt/d" "$work/roomy"
"$csrd" generate "${args[@]}" --out "$work/roomy" --resume
diff -r "$work/reference" "$work/roomy"
echo "disk_full_test: resumed on a roomier disk: identical to the uninterrupted run"

mount -o remount,size=20m "$mnt"
"$csrd" generate "${args[@]}" --out "$mnt/d" --resume
diff -r "$work/reference" "$mnt/d"
"$csrd" verify "$mnt/d"
echo "disk_full_test: resumed in place after growing the disk: identical"
