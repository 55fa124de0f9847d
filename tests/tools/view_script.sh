#!/usr/bin/env bash
# softvk view without a display (SDL's offscreen video driver), driven by a
# script of input events: the first frame is byte-identical to softvk
# render's, the window shows it, a drag moves the camera, a mode key and R
# give softvk render's image in that mode, D writes the depth, a resize
# resizes the render target, and quitting exits 0.
#   view_script.sh SOFTVK OUT_DIR
set -euo pipefail
softvk="$1" out="$2"
fail() { echo "view_script: $*" >&2; exit 1; }
rm -rf "$out" && mkdir -p "$out" && cd "$out"
cat > script.txt <<'SCRIPT'
screenshot first.png
window window.png
drag left 40 10
screenshot dragged.png
drag right 30 -20
wheel 2
screenshot panned.png
key 4
key r
screenshot flat.png
depth flat.pfm
resize 320 200
screenshot small.png
quit
SCRIPT
SDL_VIDEODRIVER=offscreen "$softvk" view demo --size 400x300 --script script.txt > view.log 2>&1 || fail "exit status $? (view.log: $(cat view.log))"
"$softvk" render demo --size 400x300 -o render.png > /dev/null
"$softvk" render demo --size 400x300 --mode flat -o render-flat.png > /dev/null
cmp -s first.png render.png || fail "the first frame differs from softvk render's"
cmp -s window.png first.png || fail "the window's pixels are not the frame"
! cmp -s dragged.png first.png || fail "the drag did not move the camera"
! cmp -s panned.png dragged.png || fail "the pan and the wheel did not move the camera"
cmp -s flat.png render-flat.png || fail "key 4 then R is not softvk render --mode flat"
[ "$(stat -c %s flat.pfm)" -gt $((400 * 300 * 4)) ] || fail "the depth PFM is too small"
size=$(od -An -tu1 -j16 -N8 small.png | tr -s ' ' | sed 's/^ //')
[ "$size" = "0 0 1 64 0 0 0 200" ] || fail "after the resize the frame is not 320x200 (PNG size bytes: $size)"
echo "view_script: every scripted check passed"
