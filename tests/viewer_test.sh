#!/usr/bin/env bash
# End-to-end checks of aer-view: errors before a window opens, then, under a virtual X server
# (xvfb-run, Mesa), scripted screenshots: size, not blank, and the same image as `aer render` for
# the same camera file and size. Usage: viewer_test.sh AER_VIEW AER. Exit 77 (skipped) without
# xvfb-run.
set -u
view=$1
aer=$2

# Part 1, no display needed: files are checked before the window opens.
if [ -z "${AER_VIEWER_TEST_INNER:-}" ]; then
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  passed=0 failed=0
  ok() { passed=$((passed + 1)); }
  bad() { echo "FAIL: $*"; failed=$((failed + 1)); }
  # expect_error NAME PREFIX PATTERN CMD...: exit 1, stderr starts with PREFIX and matches PATTERN.
  expect_error() {
    local name=$1 prefix=$2 pattern=$3; shift 3
    "$@" >"$tmp/out" 2>"$tmp/err"
    local rc=$?
    if [ $rc -ne 1 ]; then bad "$name: exit $rc, expected 1 ($(cat "$tmp/err"))"; return; fi
    if ! grep -q "^$prefix" "$tmp/err"; then bad "$name: stderr lacks '$prefix': $(cat "$tmp/err")"; return; fi
    if ! grep -qE -e "$pattern" "$tmp/err"; then bad "$name: stderr '$(cat "$tmp/err")' lacks /$pattern/"; return; fi
    ok
  }
  "$aer" gen terrain --faces 20000 -o "$tmp/t.ply" >/dev/null || bad "aer gen failed"
  printf 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1 2\n' >"$tmp/broken.ply"
  head -c 100 "$tmp/t.ply" >"$tmp/cut.ply"
  printf 'AERBAKE\0garbage' >"$tmp/bad.aer"
  printf '{"eye": [0, 0], "target": [0, 0, 0]}' >"$tmp/bad-cam.json"
  printf '{"eye": [0, 0, 0], "target": [0, 0, 0]}' >"$tmp/same-cam.json"
  expect_error "missing file" "aer: " "missing.ply" env -u DISPLAY "$view" "$tmp/missing.ply"
  expect_error "broken PLY" "aer: " "broken.ply" env -u DISPLAY "$view" "$tmp/broken.ply"
  expect_error "truncated PLY" "aer: " "cut.ply" env -u DISPLAY "$view" "$tmp/cut.ply"
  expect_error "corrupt .aer" "aer: " "bad.aer" env -u DISPLAY "$view" "$tmp/bad.aer"
  expect_error "bad camera" "aer: " "bad-cam.json.*eye" env -u DISPLAY "$view" "$tmp/t.ply" --camera "$tmp/bad-cam.json"
  expect_error "degenerate camera" "aer: " "same-cam.json.*same point" env -u DISPLAY "$view" "$tmp/t.ply" --camera "$tmp/same-cam.json"
  expect_error "bad size" "aer: " "--size" env -u DISPLAY "$view" "$tmp/t.ply" --size 0x10
  expect_error "bad method" "aer: " "unknown method" env -u DISPLAY "$view" "$tmp/t.ply" --method phong
  expect_error "bad display" "aer: " "--display" env -u DISPLAY "$view" "$tmp/t.ply" --display shiny
  expect_error "no display" "aer-view: " "cannot open a window \(no display\).*xvfb-run.*aer render" \
    env -u DISPLAY "$view" "$tmp/t.ply"
  "$view" --help >"$tmp/out" 2>&1 && grep -q -- "--screenshot" "$tmp/out" && ok || bad "--help lacks --screenshot"
  echo "viewer_test (no display): $passed passed, $failed failed"
  [ "$failed" -eq 0 ] || exit 1

  if ! command -v xvfb-run >/dev/null; then
    echo "viewer_test: xvfb-run not found (apt install xvfb xauth): window checks skipped"
    exit 77
  fi
  export AER_VIEWER_TEST_INNER=1
  export LIBGL_ALWAYS_SOFTWARE=${LIBGL_ALWAYS_SOFTWARE:-1}  # Mesa llvmpipe, like aer render on CPUs
  xvfb-run -a -s "-screen 0 1280x1024x24" bash "$0" "$@"
  exit $?
fi

# Part 2, inside xvfb-run.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
passed=0 failed=0
ok() { passed=$((passed + 1)); }
bad() { echo "FAIL: $*"; failed=$((failed + 1)); }
run() {  # run NAME CMD...: exit 0 within 300 s
  local name=$1; shift
  if timeout 300 "$@" >"$tmp/out" 2>"$tmp/err"; then ok; else bad "$name: exit $?: $(cat "$tmp/err")"; fi
}

# png_check FILE W H: prints nothing and exits 0 when FILE is a W x H 8-bit RGB or RGBA PNG with at
# least 16 distinct colours. png_compare A B: mean and max channel difference, and the share of
# pixels off by more than 8 (exits 1 when mean > 0.5 or share > 1%). tests/pngread.py decodes.
cat >"$tmp/png.py" <<'EOF'
import sys
import numpy as np

sys.path.insert(0, sys.argv[1])
from pngread import read_png

def load(path):
    try:
        px = read_png(path)[:, :, :3].astype(np.int32)
    except (AssertionError, RuntimeError) as e:
        sys.exit(f"{path}: {e}")
    return px.shape[1], px.shape[0], px

if sys.argv[2] == "check":
    w, h, px = load(sys.argv[3])
    if (w, h) != (int(sys.argv[4]), int(sys.argv[5])):
        sys.exit(f"{sys.argv[3]}: {w}x{h}, expected {sys.argv[4]}x{sys.argv[5]}")
    distinct = len(np.unique((px[:, :, 0] << 16) | (px[:, :, 1] << 8) | px[:, :, 2]))
    if distinct < 16:
        sys.exit(f"{sys.argv[3]}: only {distinct} distinct colours (blank?)")
else:
    wa, ha, a = load(sys.argv[3])
    wb, hb, b = load(sys.argv[4])
    if (wa, ha) != (wb, hb):
        sys.exit(f"sizes differ: {wa}x{ha} vs {wb}x{hb}")
    d = np.abs(a - b).max(axis=2)
    mean, worst, share = d.mean(), int(d.max()), (d > 8).mean()
    print(f"mean {mean:.3f} max {worst} off>8 {100 * share:.2f}%")
    if mean > 0.5 or share > 0.01:
        sys.exit(1)
EOF
tests_dir=$(cd "$(dirname "$0")" && pwd)
png() { "${AER_TEST_PYTHON:-python3}" "$tmp/png.py" "$tests_dir" "$@"; }

"$aer" gen terrain --faces 20000 -o "$tmp/t.ply" >/dev/null || bad "aer gen failed"
"$aer" bake "$tmp/t.ply" -o "$tmp/t.aer" >/dev/null || bad "aer bake failed"
# A camera that is not the default orbit, in the format both tools read.
"$aer" render "$tmp/t.ply" -o "$tmp/dummy.png" --size 64x64 --azimuth 75 --elevation 40 --distance 1.8 \
  --save-camera "$tmp/cam.json" >/dev/null || bad "aer render --save-camera failed"

# The default view, then the camera file, for a mesh (baked in the viewer) and a .aer file.
run "screenshot default" "$view" "$tmp/t.ply" --screenshot "$tmp/v-default.png" --size 320x240
png check "$tmp/v-default.png" 320 240 && ok || bad "default screenshot"
run "render default" "$aer" render "$tmp/t.ply" -o "$tmp/r-default.png" --size 320x240
png compare "$tmp/v-default.png" "$tmp/r-default.png" >"$tmp/cmp" && ok || bad "default view differs from aer render: $(cat "$tmp/cmp")"
# --up y: the viewer orbits about y and bakes the key light for it, as aer render --up y does.
run "screenshot up y" "$view" "$tmp/t.ply" --screenshot "$tmp/v-up.png" --size 320x240 --up y
run "render up y" "$aer" render "$tmp/t.ply" -o "$tmp/r-up.png" --size 320x240 --up y
png compare "$tmp/v-up.png" "$tmp/r-up.png" >"$tmp/cmp" && ok || bad "--up y: aer-view and aer render differ: $(cat "$tmp/cmp")"
if png compare "$tmp/v-default.png" "$tmp/v-up.png" >/dev/null 2>&1; then bad "--up y did not change the view"; else ok; fi
# --projection ortho: the home orbit, orthographic, as aer render --projection ortho draws it.
run "screenshot ortho" "$view" "$tmp/t.aer" --screenshot "$tmp/v-ortho.png" --size 320x240 --projection ortho
run "render ortho" "$aer" render "$tmp/t.aer" -o "$tmp/r-ortho.png" --size 320x240 --projection ortho
png compare "$tmp/v-ortho.png" "$tmp/r-ortho.png" >"$tmp/cmp" && ok || bad "--projection ortho: aer-view and aer render differ: $(cat "$tmp/cmp")"
if png compare "$tmp/v-default.png" "$tmp/v-ortho.png" >/dev/null 2>&1; then bad "--projection ortho did not change the view"; else ok; fi

for method in aer lambert exaggerated radiance-scaling; do
  for input in t.ply t.aer; do
    name="$method-${input/./-}"
    run "screenshot $name" "$view" "$tmp/$input" --screenshot "$tmp/v-$name.png" --frames 3 \
      --camera "$tmp/cam.json" --size 400x300 --method "$method"
    png check "$tmp/v-$name.png" 400 300 && ok || bad "screenshot $name"
    run "render $name" "$aer" render "$tmp/$input" -o "$tmp/r-$name.png" --camera "$tmp/cam.json" \
      --size 400x300 --method "$method"
    png compare "$tmp/v-$name.png" "$tmp/r-$name.png" >"$tmp/cmp" && ok ||
      bad "$name: aer-view and aer render differ for the same camera: $(cat "$tmp/cmp")"
  done
done
# The camera changes the image (the comparison above is not vacuous).
if png compare "$tmp/v-default.png" "$tmp/v-aer-t-ply.png" >/dev/null 2>&1; then
  bad "the camera file did not change the view"
else ok; fi

# Display modes: patches and smooth regions need the hierarchy (a mesh, not a .aer).
run "display patches" "$view" "$tmp/t.ply" --screenshot "$tmp/v-patches.png" --size 320x240 --display patches --level 2
png check "$tmp/v-patches.png" 320 240 && ok || bad "patches screenshot"
run "display level" "$view" "$tmp/t.aer" --screenshot "$tmp/v-level.png" --size 320x240 --display level --level 3
png check "$tmp/v-level.png" 320 240 && ok || bad "level screenshot"
run "display level 1" "$view" "$tmp/t.aer" --screenshot "$tmp/v-level1.png" --size 320x240 --display level --level 1
if png compare "$tmp/v-level.png" "$tmp/v-level1.png" >/dev/null 2>&1; then
  bad "levels 1 and 3 look the same"
else ok; fi
# Smooth regions are the paper style's (SPEC §2.5): shown for --style paper, refused by name otherwise.
run "display smooth paper" "$view" "$tmp/t.ply" --style paper --screenshot "$tmp/v-smooth.png" --size 320x240 \
  --display smooth
png check "$tmp/v-smooth.png" 320 240 && ok || bad "smooth regions screenshot"
timeout 300 "$view" "$tmp/t.ply" --screenshot "$tmp/v-nope.png" --size 320x240 --display smooth >"$tmp/out" 2>"$tmp/err"
rc=$?
[ $rc -eq 1 ] && grep -q "^aer: --display smooth: the adaptive style has no smooth regions" "$tmp/err" &&
  [ ! -e "$tmp/v-nope.png" ] && ok || bad "--display smooth, adaptive: exit $rc, $(cat "$tmp/err")"
timeout 300 "$view" "$tmp/t.aer" --screenshot "$tmp/v-nope.png" --size 320x240 --display smooth >"$tmp/out" 2>"$tmp/err"
rc=$?
[ $rc -eq 1 ] && grep -q "^aer: .*hierarchy" "$tmp/err" && [ ! -e "$tmp/v-nope.png" ] && ok ||
  bad "--display smooth on a .aer: exit $rc, $(cat "$tmp/err")"

# The window with its panel: the whole window, not the 3D view alone.
run "with panel" "$view" "$tmp/t.ply" --screenshot "$tmp/v-panel.png" --size 800x600 --with-panel
png check "$tmp/v-panel.png" 800 600 && ok || bad "panel screenshot"

echo "viewer_test (xvfb): $passed passed, $failed failed"
[ "$failed" -eq 0 ]
