#!/usr/bin/env bash
# The .pth converter end to end: installs Debian's python3-torch if missing, generates a
# small dataset, exports it in the CSRD layout, converts the JSON dicts with
# scripts/csrd_json_to_pth.py and torch.loads every file, printing its structure.
# Usage: scripts/test_pth_export.sh [path/to/csrd]   (default: build/csrd)
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
csrd="${1:-$here/build/csrd}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# Debian's python3-torch serves /usr/bin/python3, which a pyenv/venv python3 may shadow.
find_python() {
  for py in python3 /usr/bin/python3; do
    if "$py" -c "import torch" 2>/dev/null; then echo "$py"; return 0; fi
  done
  return 1
}
if ! PY="$(find_python)"; then
  echo "installing python3-torch (Debian) ..."
  if [ "$(id -u)" = 0 ]; then apt-get update -qq && apt-get install -y -qq python3-torch >/dev/null
  else sudo apt-get update -qq && sudo apt-get install -y -qq python3-torch >/dev/null; fi
  PY="$(find_python)" || { echo "python3-torch installed but no python3 imports torch" >&2; exit 1; }
fi
echo "using $PY (torch $("$PY" -c 'import torch; print(torch.__version__)'))"

"$csrd" generate --preset csrd5 --frames 4 --no-images --out "$work/ds" >/dev/null
"$csrd" export --dataset "$work/ds" --format csrd --out "$work/csrd" 2>/dev/null
"$PY" "$here/scripts/csrd_json_to_pth.py" "$work/csrd/annotation"
"$PY" - "$work/csrd/annotation" <<'PY'
import os, sys, torch
d = sys.argv[1]
def load(n):
    try:
        return torch.load(os.path.join(d, n + ".pth"), weights_only=False)
    except TypeError:  # torch < 1.13 has no weights_only
        return torch.load(os.path.join(d, n + ".pth"))
fp, fps, fv, sk, top = (load(n) for n in ("fp", "fps", "fv", "fv_sk_box", "f_top_bbox_pid"))
k = next(iter(fp)); print("fp:", len(fp), "entries, e.g.", repr(k), "->", fp[k])
f = next(iter(fps)); p = next(iter(fps[f]))
print("fps:", len(fps), "frames; key types", type(f).__name__, type(p).__name__, "e.g. fps[%d][%d] =" % (f, p), fps[f][p])
k = next(iter(fv)); print("fv:", len(fv), "entries, e.g.", repr(k), "->", fv[k][:2], "...")
k = next(iter(sk)); kp, box = sk[k]
t_kp, t_box = torch.tensor(kp), torch.tensor(box)
print("fv_sk_box:", len(sk), "entries, e.g.", repr(k), "-> tuple(keypoints", tuple(t_kp.shape), ", boxes", tuple(t_box.shape), ")")
k = next(iter(top)); print("f_top_bbox_pid:", len(top), "entries, e.g.", repr(k), "->", top[k][:1], "...")
assert isinstance(f, int) and isinstance(p, int)
assert t_kp.dim() == 3 and t_kp.shape[1:] == (3, 17) and t_box.shape[1] == 5
assert all(len(v) == 3 for v in fp.values())
print("OK: torch.load gives the documented dict structure")
PY
