#!/usr/bin/env bash
# Generates one csrd dataset as N shards run by GNU parallel (this host, or several hosts
# with -S), then joins them with `csrd merge` and checks the result with `csrd verify`.
# Re-running the same command after a failure resumes: every shard runs with --resume and
# merge skips the frames already merged. See docs/cluster.md.
#
#   scripts/parallel_generate.sh -n SHARDS -o OUT [-j JOBS] [-S SSHLOGINS] [-k] -- GENERATE_ARGS...
#
#   -n SHARDS     number of shards (shard i of N holds frames [i*T/N, (i+1)*T/N))
#   -o OUT        the merged dataset folder; shards go to OUT.shards/shard-<i>-of-<N>
#   -j JOBS       shards run at once per host (default 1; give each --threads accordingly)
#   -S SSHLOGINS  GNU parallel --sshlogin list, e.g. ":,4/user@node1,4/node2" (":" = this
#                 host). Remote hosts need csrd at the same path and OUT on a shared file
#                 system (NFS): shards are written where the merge reads them.
#   -k            keep the shard folders after a successful merge (default: remove them)
#   GENERATE_ARGS options of `csrd generate` (--preset, --frames, --set, --threads, ...)
#
# CSRD=<path> selects the csrd binary (default: build/csrd of this checkout).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
csrd="${CSRD:-$root/build/csrd}"
shards="" out="" jobs=1 sshlogin="" keep=0
while getopts "n:o:j:S:k" opt; do
  case "$opt" in
    n) shards="$OPTARG" ;; o) out="$OPTARG" ;; j) jobs="$OPTARG" ;; S) sshlogin="$OPTARG" ;;
    k) keep=1 ;; *) sed -n '2,20p' "$0" >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
[ "${1:-}" = "--" ] && shift
if [ -z "$shards" ] || [ -z "$out" ] || ! [[ "$shards" =~ ^[1-9][0-9]*$ ]]; then
  sed -n '2,20p' "$0" >&2
  exit 2
fi
command -v parallel >/dev/null || { echo "parallel_generate: GNU parallel is not installed (apt-get install parallel)" >&2; exit 2; }
[ -x "$csrd" ] || { echo "parallel_generate: no csrd binary at $csrd (build first or set CSRD)" >&2; exit 2; }

out="$(realpath -m "$out")"
shard_root="$out.shards"
mkdir -p "$shard_root"
shard_dir() { printf '%s/shard-%03d-of-%03d' "$shard_root" "$1" "$shards"; }

# One job per shard; {} is the shard index. The generate arguments are quoted once here
# so that parallel (and ssh) pass them through unchanged.
generate_args="$(printf '%q ' "$@")"
parallel_args=(--jobs "$jobs" --halt now,fail=1 --line-buffer --tagstring 'shard {}')
[ -n "$sshlogin" ] && parallel_args+=(--sshlogin "$sshlogin")
seq 0 $((shards - 1)) | parallel "${parallel_args[@]}" \
  "$(printf '%q' "$csrd") generate $generate_args --shard {}/$shards --resume --out $(printf '%q' "$shard_root")/shard-\$(printf %03d {})-of-$(printf %03d "$shards")"

dirs=()
for ((i = 0; i < shards; ++i)); do dirs+=("$(shard_dir "$i")"); done
"$csrd" merge "$out" "${dirs[@]}"
"$csrd" verify "$out"
if [ "$keep" -eq 0 ]; then rm -rf "$shard_root"; fi
