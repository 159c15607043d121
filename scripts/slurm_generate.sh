#!/usr/bin/env bash
# Submits one csrd dataset to Slurm as an array job (one shard per array task) and a merge
# job that starts when every task succeeded (--dependency=afterok). Tasks run with
# --resume, so a requeued or re-submitted task finishes where the killed one stopped;
# re-running this script after a failure resumes the whole dataset. See docs/cluster.md.
#
#   scripts/slurm_generate.sh -n SHARDS -o OUT [-c CPUS] [-p PARTITION] [-t TIME] [-k]
#                             [-x "EXTRA SBATCH ARGS"] -- GENERATE_ARGS...
#
#   -n SHARDS     array tasks 0..SHARDS-1; task i generates --shard i/SHARDS
#   -o OUT        the merged dataset; shards go to OUT.shards/shard-<i>-of-<N>, logs to
#                 OUT.shards/logs/ (OUT must be on a file system every node sees)
#   -c CPUS       --cpus-per-task and csrd --threads (default 2)
#   -p PARTITION  -t TIME   passed to sbatch as --partition / --time
#   -k            keep the shard folders after the merge
#   -x ARGS       more sbatch arguments for both jobs (e.g. "--account=abc --mem=4G")
#
# Prints the two job ids. CSRD=<path> selects the csrd binary (default build/csrd).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
csrd="$(realpath -m "${CSRD:-$root/build/csrd}")"
shards="" out="" cpus=2 partition="" time_limit="" keep=0 extra=""
usage() { sed -n '2,19p' "$0" >&2; exit 2; }
while getopts "n:o:c:p:t:kx:" opt; do
  case "$opt" in
    n) shards="$OPTARG" ;; o) out="$OPTARG" ;; c) cpus="$OPTARG" ;; p) partition="$OPTARG" ;;
    t) time_limit="$OPTARG" ;; k) keep=1 ;; x) extra="$OPTARG" ;; *) usage ;;
  esac
done
shift $((OPTIND - 1))
[ "${1:-}" = "--" ] && shift
[ -n "$shards" ] && [ -n "$out" ] && [[ "$shards" =~ ^[1-9][0-9]*$ ]] || usage
command -v sbatch >/dev/null || { echo "slurm_generate: sbatch not found (is this a Slurm login node?)" >&2; exit 2; }
[ -x "$csrd" ] || { echo "slurm_generate: no csrd binary at $csrd (build first or set CSRD)" >&2; exit 2; }

out="$(realpath -m "$out")"
shard_root="$out.shards"
mkdir -p "$shard_root/logs"
common=(--parsable --chdir "$shard_root")
[ -n "$partition" ] && common+=(--partition "$partition")
[ -n "$time_limit" ] && common+=(--time "$time_limit")
# shellcheck disable=SC2206  # extra is a list of sbatch words by design
[ -n "$extra" ] && common+=($extra)

q() { printf '%q ' "$@"; }  # each word quoted, followed by a space
q1() { printf '%q' "$1"; }
n3="$(printf %03d "$shards")"
shard_cmd="i=\$SLURM_ARRAY_TASK_ID; exec $(q1 "$csrd") generate $(q "$@") --threads $cpus \
--shard \$i/$shards --resume --out $(q1 "$shard_root")/shard-\$(printf %03d \$i)-of-$n3"
array_id="$(sbatch "${common[@]}" --job-name csrd-gen --array "0-$((shards - 1))" \
  --cpus-per-task "$cpus" --requeue --output "$shard_root/logs/shard-%a.out" \
  --wrap "$shard_cmd")"
array_id="${array_id%%;*}"

dirs=""
for ((i = 0; i < shards; ++i)); do dirs+="$(q "$(printf '%s/shard-%03d-of-%s' "$shard_root" "$i" "$n3")")"; done
merge_cmd="$(q1 "$csrd") merge $(q1 "$out") $dirs&& $(q1 "$csrd") verify $(q1 "$out")"
[ "$keep" -eq 0 ] && merge_cmd+=" && find $(q1 "$shard_root") -mindepth 1 -maxdepth 1 -name 'shard-*' -exec rm -rf {} +"
merge_id="$(sbatch "${common[@]}" --job-name csrd-merge --dependency "afterok:$array_id" \
  --cpus-per-task 1 --output "$shard_root/logs/merge.out" --wrap "$merge_cmd")"
merge_id="${merge_id%%;*}"
echo "slurm_generate: array job $array_id ($shards shards), merge job $merge_id (afterok:$array_id)"
echo "slurm_generate: logs in $shard_root/logs/, dataset -> $out"
