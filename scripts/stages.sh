# Resumable stages for the long measuring scripts (remeasure.sh, calibrate_detector.sh); source
# it after setting $work. `stage NAME CMD...` runs CMD unless $work/logs/NAME.done exists, with
# its output in $work/logs/NAME.log; the marker is written only on success.
mkdir -p "$work/logs"
stage() {
  local name="$1"
  shift
  if [[ -e "$work/logs/$name.done" ]]; then return 0; fi
  echo "[$(date -u +%H:%M:%S)] $name" >&2
  "$@" >"$work/logs/$name.log" 2>&1 || {
    echo "stage $name failed; see $work/logs/$name.log" >&2
    return 1
  }
  touch "$work/logs/$name.done"
}
