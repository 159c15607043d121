#!/usr/bin/env bash
# report.html in a real browser: a small bench run, then headless Chromium loads the report
# (scripts inlined, no network) and the test reads back its DOM. Passes when the page's
# script finished without error (body data-ready="1") and drew every chart (a canvas each:
# leaderboard, two accuracy curves, per-frame errors, the opened frame's BEV and its two
# first-person views with the detections) and the FPV sheet; and when a report written without the plotting libraries shows its notice and
# keeps its tables. Leaves screenshots beside the reports for a look.
#   report_in_browser.sh CSRD_BINARY CHROMIUM WORK_DIR
set -euo pipefail
csrd="$1" chromium="$2" work="$3"
rm -rf "$work"
mkdir -p "$work"
fail() { echo "report_in_browser: $*" >&2; exit 1; }

"$csrd" bench --preset csrd2 --set splits.train=0 --set splits.test=6 --set image.width=512 \
  --set image.height=384 --methods bevsee,csrd-ray --figures 1 --out "$work/bench" \
  --cache "$work/cache" --threads 2 >"$work/bench.log" 2>&1 || { tail -20 "$work/bench.log"; fail "csrd bench failed"; }

browse() {  # REPORT DOM_OUT PNG_OUT
  # Root in a container needs --no-sandbox; virtual time lets the page's promises settle.
  local flags=(--headless=new --no-sandbox --disable-gpu --hide-scrollbars --mute-audio
               --no-first-run --disable-extensions --virtual-time-budget=20000)
  timeout 180 "$chromium" "${flags[@]}" --dump-dom "file://$1" >"$2" 2>"$2.log" || fail "chromium failed on $1 ($(tail -3 "$2.log"))"
  timeout 180 "$chromium" "${flags[@]}" --window-size=1400,5200 --screenshot="$3" "file://$1" >/dev/null 2>&1 || true
}

report="$work/bench/report.html"
grep -q "vega-lite" "$report" || fail "$report does not inline the plotting libraries (scripts/setup_report_js.sh)"
if grep -qE '(src|href)="(https?:)?//' "$report"; then fail "$report loads something from the network"; fi
browse "$report" "$work/dom.html" "$work/report.png"
grep -q 'data-ready="1"' "$work/dom.html" || fail "the page's script did not finish: $(grep -o 'data-error="[^"]*"' "$work/dom.html" || echo 'no error recorded')"
canvases=$(grep -o '<canvas' "$work/dom.html" | wc -l)
((canvases >= 7)) || fail "expected >= 7 charts (board, 2 curves, per frame, BEV, 2 first-person views), the page drew $canvases"
grep -q '<img src="data:image/jpeg;base64,' "$work/dom.html" || fail "the opened frame shows no FPV sheet"
grep -q 'id="no-scripts" class="notice" hidden' "$work/dom.html" || fail "the missing-libraries notice shows although they are inlined"

# A link to a frame opens it for that method.
frame=$(grep -o '<option value="[0-9]*">[0-9]*</option>' "$work/dom.html" | tail -1 | grep -o 'value="[0-9]*"' | grep -o '[0-9]*' || true)
[[ -n "$frame" ]] || fail "the frame picker lists no frame"
browse "$report#frame=$frame&method=csrd-ray" "$work/dom_link.html" "$work/report_link.png"
grep -q "Frame $frame, csrd-ray:" "$work/dom_link.html" || fail "report.html#frame=$frame&method=csrd-ray did not open that frame"

# Without the libraries: the notice, the tables, no charts, no script error.
mkdir -p "$work/bare"
CSRD_REPORT_JS_DIR="$work/nowhere" "$csrd" bench --preset csrd2 --set splits.train=0 --set splits.test=6 \
  --set image.width=512 --set image.height=384 --methods bevsee,csrd-ray --figures 1 --out "$work/bare/bench" \
  --cache "$work/cache" --threads 2 >"$work/bare/bench.log" 2>&1 || fail "csrd bench without libraries failed"
browse "$work/bare/bench/report.html" "$work/bare/dom.html" "$work/bare/report.png"
grep -q 'data-ready="1"' "$work/bare/dom.html" || fail "without libraries the page's script did not finish"
grep -q 'id="no-scripts" class="notice">' "$work/bare/dom.html" || fail "without libraries the notice is not shown"
grep -q 'table class="board sortable measured"' "$work/bare/dom.html" || fail "without libraries the leaderboard table is missing"
if grep -q '<canvas' "$work/bare/dom.html"; then fail "without libraries the page still drew charts"; fi
echo "report_in_browser: $canvases charts drawn; screenshots $work/report.png, $work/bare/report.png"
