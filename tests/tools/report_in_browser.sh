#!/usr/bin/env bash
# Opens softvk compare's HTML report in headless Chromium (Debian's chromium,
# scripts/install-deps) and checks what a reader sees: the images load, the
# summary table has a row per scene, the driver versions and the validation
# status are stated, every link goes to a file beside the report, and the
# rules listed are those that fired. Keeps a screenshot in the report folder.
#   report_in_browser.sh SOFTVK SCENE_DIR OUT_DIR
set -euo pipefail
softvk="$1" scenes="$2" out="$3"
fail() { echo "report_in_browser: $*" >&2; exit 1; }
command -v chromium >/dev/null || fail "chromium is not installed (scripts/install-deps installs it)"
rm -rf "$out"
"$softvk" compare "$scenes/alpha_stack.json" demo --validation --report "$out" >/dev/null 2>&1 || fail "softvk compare failed"
for f in report.html report.json lavapipe-rules.md shading.md accuracy.md; do [ -s "$out/$f" ] || fail "$f is missing"; done

# Every link and image source: a data: URI or a file in the folder.
grep -o -E '(href|src)="[^"]*"' "$out/report.html" | sed -E 's/^(href|src)="//; s/"$//' | while read -r target; do
  case "$target" in
    data:image/png\;base64,*) ;;
    *) [ -f "$out/$target" ] || fail "links to '$target', which is not in the report folder" ;;
  esac
done

browser=(chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking
         --disable-component-update --disable-sync --user-data-dir="$out/chromium-profile" --virtual-time-budget=5000)
timeout 120 "${browser[@]}" --dump-dom "file://$(realpath "$out")/report.html" > "$out/dom.html" 2> "$out/chromium.log" ||
  fail "chromium --dump-dom failed (log: $out/chromium.log)"
grep -q 'data-images-loaded="6 of 6"' "$out/dom.html" || fail "not every image loaded: $(grep -o 'data-images-loaded="[^"]*"' "$out/dom.html" || echo 'the load script did not run')"
rows=$(perl -0ne 'print $1 if m{<table id="summary">(.*?)</table>}s' "$out/dom.html" | grep -o '<tr>' | wc -l)
[ "$rows" -eq 3 ] || fail "the summary table has $rows rows, not a header and 2 scenes"
grep -q 'against lavapipe: llvmpipe.*Mesa 2' "$out/dom.html" || fail "the lavapipe and Mesa versions are not stated"
grep -q 'Validation: VK_LAYER_KHRONOS_validation on for every scene, 0 error(s)' "$out/dom.html" || fail "the validation status is not stated"
grep -q '<th title="the same for lavapipe' "$out/dom.html" || fail "the timing columns are not explained"
# alpha_stack: the 8-bit blend rule fired; a rule with no pixel is only counted.
grep -q '<td>lavapipe-8bit-blend</td>' "$out/dom.html" || fail "the rule that fired is not listed"
grep -q 'other rule(s) could apply to this scene and explained no pixel' "$out/dom.html" || fail "idle rules are not summarised"
idle_listed=$(grep -c '<td>lavapipe-8bit-filtering</td>' "$out/dom.html" || true)
[ "$idle_listed" -eq 0 ] || fail "a rule that explained no pixel is listed"

timeout 120 "${browser[@]}" --window-size=1400,2200 --screenshot="$(realpath "$out")/screenshot.png" "file://$(realpath "$out")/report.html" \
  >> "$out/chromium.log" 2>&1 || fail "chromium --screenshot failed"
[ "$(stat -c %s "$out/screenshot.png")" -gt 20000 ] || fail "the screenshot is nearly empty"
echo "report_in_browser: the report renders in Chromium; screenshot $out/screenshot.png"
