#!/usr/bin/env bash
# softvk view without a display (SDL's offscreen video driver), driven by a
# script of input events: the first frame is byte-identical to softvk
# render's, the window shows it (with the display drawn by softvk over its
# top, and alone with F1), a drag moves the camera, a mode key and R
# give softvk render's image in that mode, D writes the depth, C compares
# the view with lavapipe on the display, a resize
# resizes the render target, and quitting exits 0.
#   view_script.sh SOFTVK OUT_DIR
set -euo pipefail
softvk="$1" out="$2"
fail() { echo "view_script: $*" >&2; exit 1; }
rm -rf "$out" && mkdir -p "$out" && cd "$out"
cat > script.txt <<'SCRIPT'
screenshot first.png
screenshot first-bottom.png 300
window window-hud.png
window window-hud-bottom.png 300
key F1
window window.png
key F1
drag left 40 10
screenshot dragged.png
drag right 30 -20
wheel 2
screenshot panned.png
key 4
key r
screenshot flat.png
depth flat.pfm
key c
window compared.png
resize 320 200
screenshot small.png
quit
SCRIPT
SDL_VIDEODRIVER=offscreen "$softvk" view demo --size 640x480 --script script.txt > view.log 2>&1 || fail "exit status $? (view.log: $(cat view.log))"
"$softvk" render demo --size 640x480 -o render.png > /dev/null
"$softvk" render demo --size 640x480 --mode flat -o render-flat.png > /dev/null
cmp -s first.png render.png || fail "the first frame differs from softvk render's"
cmp -s window.png first.png || fail "with the display off (F1), the window's pixels are not the frame"
! cmp -s window-hud.png first.png || fail "the display does not show in the window"
cmp -s window-hud-bottom.png first-bottom.png || fail "below the display, the window's pixels are not the frame"
! cmp -s dragged.png first.png || fail "the drag did not move the camera"
! cmp -s panned.png dragged.png || fail "the pan and the wheel did not move the camera"
cmp -s flat.png render-flat.png || fail "key 4 then R is not softvk render --mode flat"
[ "$(stat -c %s flat.pfm)" -gt $((640 * 480 * 4)) ] || fail "the depth PFM is too small"
grep -q 'compared with lavapipe: coverage mismatches 0, within 1 LSB 99\.[0-9]*%, max' view.log ||
  fail "C did not compare the view with lavapipe (lavapipe is needed: scripts/install-deps): $(grep lavapipe view.log || true)"
! cmp -s compared.png window-hud.png || fail "the comparison is not on the display"
size=$(od -An -tu1 -j16 -N8 small.png | tr -s ' ' | sed 's/^ //')
[ "$size" = "0 0 1 64 0 0 0 200" ] || fail "after the resize the frame is not 320x200 (PNG size bytes: $size)"
echo "view_script: every scripted check passed"
