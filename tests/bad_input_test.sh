#!/usr/bin/env bash
# Bad input, end to end (issue 10): nothing crashes, nothing is half-written.
#   bad_input_test.sh AER_BINARY SOURCE_DIR
# For every file of tests/data/bad (made by scripts/make-bad-corpus.sh), `aer info`, `aer bake`,
# `aer render` and `aer export` either give a valid result or exit 1 with "aer: <file>: <problem>"; never a
# signal, a hang or a sanitizer report, and a failed command leaves its output folder empty. Then
# damaged and stale .aer files, outputs that cannot be written (missing, read-only and full
# folders, a FIFO, a file-size limit) and a missing or failing EGL.
set -u
aer=$1
src=$2
corpus=$src/tests/data/bad
tmp=$(mktemp -d)
mounts=()
cleanup() {
  for m in "${mounts[@]}"; do umount "$m" 2>/dev/null; done
  chmod -R u+rwx "$tmp" 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
passed=0 failed=0 skipped=0
ok() { passed=$((passed + 1)); }
bad() { echo "FAIL: $*"; failed=$((failed + 1)); }
skip() { echo "SKIP: $*"; skipped=$((skipped + 1)); }

# --- expected outcomes -------------------------------------------------------------------------
# file | info | bake and render. "ok", or an extended regex the "aer: <file>: ..." message must
# match. Decisions worth a word:
#   coords_1e30: finite, but face cross products and the camera's lookAt overflow float; the
#     loader refuses coordinates beyond 1e9 ("coordinates too large"), the bound below which
#     every area, normal and squared distance of the pipeline stays finite.
#   all_degenerate, repeated_corners, single_point, coords_1e-30 (areas underflow): no face has
#     a positive area. SPEC §1 keeps degenerate faces among valid ones, but with none valid there
#     is nothing to shade and (single point) no extent to frame, and an all-background image would
#     look like a camera bug; so `info` describes the mesh (all faces degenerate) and `bake` and
#     `render` refuse it.
#   unused_nan_vertex, unused_far_vertex: SPEC §1 refuses any non-finite coordinate, even on a
#     vertex no face uses, and aer's PLY, OFF and OBJ readers see every vertex of the file.
#   index_negative_relative.obj: OBJ's negative indices count back from the last vertex: valid.
expectations=$(cat <<'EOF'
empty.ply                       | empty file                     | empty file
empty.obj                       | empty file                     | empty file
header_only.ply                 | truncated                      | truncated
truncated_binary.ply            | truncated                      | truncated
truncated_face.ply              | truncated                      | truncated
huge_face_count.ply             | declares 2147483648 face       | declares 2147483648 face
huge_vertex_count.ply           | truncated                      | truncated
long_face_list.ply              | list length 255                | list length 255
no_end_header.ply               | no end_header                  | no end_header
truncated.stl                   | cannot parse                   | cannot parse
truncated_binary.stl            | cannot parse                   | cannot parse
index_zero.obj                  | cannot parse.*index            | cannot parse.*index
index_negative_relative.obj     | ok                             | ok
index_negative_out_of_range.obj | out of range                   | out of range
index_far.obj                   | out of range                   | out of range
index_one_past.obj              | out of range                   | out of range
index_negative.ply              | index -1 out of range          | index -1 out of range
index_far.ply                   | index 2147483647 out of range  | index 2147483647 out of range
index_out_of_range.off          | index 3 out of range           | index 3 out of range
index_out_of_range.gltf         | index out of range             | index out of range
nan.obj                         | non-finite coordinate          | non-finite coordinate
inf.obj                         | non-finite coordinate          | non-finite coordinate
nan.ply                         | non-finite coordinate          | non-finite coordinate
inf.ply                         | non-finite coordinate          | non-finite coordinate
nan_binary.ply                  | non-finite coordinate          | non-finite coordinate
float_overflow.obj              | non-finite coordinate          | non-finite coordinate
coords_1e30.obj                 | coordinates too large          | coordinates too large
coords_1e-30.obj                | ok                             | all 2 faces are degenerate
all_degenerate.obj              | ok                             | all 3 faces are degenerate
repeated_corners.obj            | ok                             | all 3 faces are degenerate
single_point.obj                | ok                             | all 2 faces are degenerate
one_triangle.obj                | ok                             | ok
one_triangle.ply                | ok                             | ok
one_triangle.off                | ok                             | ok
one_triangle_be.ply             | ok                             | ok
duplicate_faces.obj             | ok                             | ok
nonmanifold_fan.obj             | ok                             | ok
mixed_polygons.ply              | ok                             | ok
mixed_polygons.obj              | ok                             | ok
points_lines.obj                | no triangles                   | no triangles
unused_nan_vertex.obj           | non-finite coordinate          | non-finite coordinate
unused_nan_vertex.ply           | non-finite coordinate          | non-finite coordinate
unused_far_vertex.obj           | coordinates too large          | coordinates too large
random.bin                      | unknown mesh format            | unknown mesh format
random.ply                      | not a PLY file                 | not a PLY file
random.obj                      | cannot parse                   | cannot parse
random.off                      | not an OFF file                | not an OFF file
random.stl                      | cannot parse                   | cannot parse
random_body.ply                 | out of range                   | out of range
EOF
)

# --- the corpus is what the script makes --------------------------------------------------------
bash "$src/scripts/make-bad-corpus.sh" "$tmp/corpus" >/dev/null
if diff -r "$corpus" "$tmp/corpus" >"$tmp/diff"; then ok; else
  bad "tests/data/bad differs from scripts/make-bad-corpus.sh's output: $(head -5 "$tmp/diff")"
fi
listed=$(echo "$expectations" | awk -F'|' '{gsub(/ /, "", $1); print $1}' | sort)
present=$(ls "$corpus" | sort)
[ "$listed" = "$present" ] && ok ||
  bad "the table and tests/data/bad differ: $(diff <(echo "$listed") <(echo "$present") | grep '^[<>]' | tr '\n' ' ')"

# --- running one command --------------------------------------------------------------------------
run=0
# check NAME EXPECT FILE_SHOWN OUTPUT CMD...: runs CMD with a fresh empty folder $out (the caller
# puts OUTPUT, the file the command should write, inside it; "" for none) and checks the outcome.
# EXPECT is "ok" or a regex; FILE_SHOWN is the path the error message must name.
new_out() { run=$((run + 1)); out=$tmp/out$run; mkdir "$out"; }
check() {
  local name=$1 expect=$2 shown=$3 output=$4; shift 4
  timeout 300 "$@" >"$tmp/stdout" 2>"$tmp/stderr"
  local rc=$?
  local err
  err=$(head -c 600 "$tmp/stderr")
  if [ $rc -ge 124 ]; then bad "$name: exit $rc (signal or timeout): $err"; return; fi
  if grep -qE 'Sanitizer|runtime error:' "$tmp/stderr"; then bad "$name: sanitizer report: $err"; return; fi
  if [ "$expect" = ok ]; then
    if [ $rc -ne 0 ]; then bad "$name: exit $rc, expected success: $err"; return; fi
    if [ -n "$output" ]; then
      if [ ! -s "$output" ]; then bad "$name: no output $output"; return; fi
      case $output in
        *.png) [ "$(head -c 4 "$output" | od -An -tx1 | tr -d ' ')" = 89504e47 ] ||
                 { bad "$name: $output is not a PNG"; return; } ;;
        *.aer|*.ply) "$aer" info "$output" >/dev/null 2>&1 || { bad "$name: $output does not read back"; return; } ;;
      esac
      # Nothing but the output itself: no temporary left beside it.
      local others
      others=$(ls -A "$(dirname "$output")" | grep -vxF "$(basename "$output")")
      [ -z "$others" ] || { bad "$name: left $others beside $output"; return; }
    fi
    ok
    return
  fi
  if [ $rc -ne 1 ]; then bad "$name: exit $rc, expected 1 with /$expect/: $err"; return; fi
  if ! head -1 "$tmp/stderr" | grep -q '^aer: '; then bad "$name: stderr lacks 'aer: ': $err"; return; fi
  if [ -n "$shown" ] && ! grep -qF "$shown" "$tmp/stderr"; then bad "$name: message does not name $shown: $err"; return; fi
  if ! grep -qE "$expect" "$tmp/stderr"; then bad "$name: message lacks /$expect/: $err"; return; fi
  if [ -n "$output" ] && [ -n "$(ls -A "$(dirname "$output")")" ]; then
    bad "$name: a failed command left $(ls -A "$(dirname "$output")")"; return
  fi
  ok
}

# Rendering needs EGL and OpenGL 4.5; without them every render is that error, named once here.
gl=1
new_out
if ! "$aer" render "$corpus/one_triangle.obj" -o "$out/probe.png" --size 64x64 --frames 1 \
    >/dev/null 2>"$tmp/stderr"; then
  if grep -q "no OpenGL 4.5 context" "$tmp/stderr"; then
    gl=0
    skip "no OpenGL here, renders expected to fail with the EGL message: $(head -1 "$tmp/stderr")"
  else
    bad "render probe: $(head -c 600 "$tmp/stderr")"
  fi
fi

render_expect() {  # what a render should do, given what the bake should do
  if [ "$1" = ok ] && [ $gl -eq 0 ]; then echo "no OpenGL 4.5 context"; else echo "$1"; fi
}

# --- every corpus file through info, bake and render ---------------------------------------------
while IFS='|' read -r file info_expect build_expect; do
  file=$(echo "$file" | xargs)
  info_expect=$(echo "$info_expect" | sed 's/^ *//; s/ *$//')
  build_expect=$(echo "$build_expect" | sed 's/^ *//; s/ *$//')
  path=$corpus/$file
  new_out; check "info $file" "$info_expect" "$path" "" "$aer" info "$path"
  new_out; check "bake $file" "$build_expect" "$path" "$out/x.aer" "$aer" bake "$path" -o "$out/x.aer"
  new_out; check "render $file" "$(render_expect "$build_expect")" "$path" "$out/x.png" \
    "$aer" render "$path" -o "$out/x.png" --size 64x64 --frames 1
  # export bakes and weighs on the CPU: the bake's outcome, with or without OpenGL.
  new_out; check "export $file" "$build_expect" "$path" "$out/x.ply" "$aer" export "$path" -o "$out/x.ply"
done <<<"$expectations"

# --- inputs that are not files -----------------------------------------------------------------
mkdir "$tmp/dir.ply"
for cmd in info bake render export; do
  new_out
  case $cmd in
    info) check "info directory" "is a directory" "$tmp/dir.ply" "" "$aer" info "$tmp/dir.ply" ;;
    bake) check "bake directory" "is a directory" "$tmp/dir.ply" "$out/x.aer" "$aer" bake "$tmp/dir.ply" -o "$out/x.aer" ;;
    render) check "render directory" "is a directory" "$tmp/dir.ply" "$out/x.png" "$aer" render "$tmp/dir.ply" -o "$out/x.png" --size 64x64 ;;
    export) check "export directory" "is a directory" "$tmp/dir.ply" "$out/x.ply" "$aer" export "$tmp/dir.ply" -o "$out/x.ply" ;;
  esac
done
new_out; check "info missing" "no such file" "$tmp/missing.ply" "" "$aer" info "$tmp/missing.ply"
cp "$corpus/one_triangle.obj" "$tmp/unreadable.obj"
chmod 000 "$tmp/unreadable.obj"
if cat "$tmp/unreadable.obj" >/dev/null 2>&1; then
  skip "unreadable file: chmod 000 does not stop reads here (running as root)"
else
  new_out; check "info unreadable" "cannot read|ermission denied" "$tmp/unreadable.obj" "" "$aer" info "$tmp/unreadable.obj"
  new_out; check "bake unreadable" "cannot read|ermission denied" "$tmp/unreadable.obj" "$out/x.aer" "$aer" bake "$tmp/unreadable.obj" -o "$out/x.aer"
fi

# --- damaged and stale .aer files --------------------------------------------------------------
"$aer" gen terrain --faces 4000 -o "$tmp/t.ply" >/dev/null &&
  "$aer" gen terrain --faces 4000 --seed 7 -o "$tmp/other.ply" >/dev/null &&
  "$aer" bake "$tmp/t.ply" -o "$tmp/t.aer" >/dev/null || bad "cannot make the .aer fixtures"
size=$(wc -c <"$tmp/t.aer")
head -c $((size / 2)) "$tmp/t.aer" >"$tmp/half.aer"
head -c 16 "$tmp/t.aer" >"$tmp/header.aer"
head -c $((size - 1)) "$tmp/t.aer" >"$tmp/short.aer"
patch_byte() {  # patch_byte FILE OFFSET HEX: writes one byte in place
  printf "\\x$3" | dd of="$1" bs=1 seek="$2" conv=notrunc 2>/dev/null
}
flip_byte() {  # flip_byte FILE OFFSET: inverts one bit of the byte there
  local value
  value=$(od -An -tu1 -j "$2" -N1 "$1" | tr -d ' ')
  patch_byte "$1" "$2" "$(printf '%02x' $((value ^ 0x10)))"
}
cp "$tmp/t.aer" "$tmp/flip.aer"
flip_byte "$tmp/flip.aer" $((size / 2))
cp "$tmp/t.aer" "$tmp/trailer.aer"
flip_byte "$tmp/trailer.aer" $((size - 1))
cp "$tmp/t.aer" "$tmp/version.aer"
patch_byte "$tmp/version.aer" 8 63  # format version 99
cp "$tmp/t.aer" "$tmp/magic.aer"
patch_byte "$tmp/magic.aer" 0 58  # "XERBAKE"
cp "$tmp/t.aer" "$tmp/long.aer"
printf 'extra' >>"$tmp/long.aer"
for case in "half.aer|truncated" "header.aer|truncated" "short.aer|truncated" \
            "flip.aer|corrupted \(checksum mismatch\)" "trailer.aer|corrupted \(checksum mismatch\)" \
            "version.aer|format version 99" "magic.aer|corrupted or not an aer file" \
            "long.aer|corrupted|after the declared end"; do
  file=${case%%|*} expect=${case#*|}
  new_out; check "info $file" "$expect" "$tmp/$file" "" "$aer" info "$tmp/$file"
  new_out; check "render $file" "$expect" "$tmp/$file" "$out/x.png" "$aer" render "$tmp/$file" -o "$out/x.png" --size 64x64
  new_out; check "export $file" "$expect" "$tmp/$file" "$out/x.ply" "$aer" export "$tmp/$file" -o "$out/x.ply"
done
# Stale: the bake records its source mesh's hash; --check-source compares it with a mesh now.
new_out; check "info --check-source same" ok "" "" "$aer" info "$tmp/t.aer" --check-source "$tmp/t.ply"
grep -q "up to date" "$tmp/stdout" && ok || bad "info --check-source does not say up to date: $(cat "$tmp/stdout")"
new_out; check "info --check-source stale" "stale: baked from another mesh \(source hash [0-9a-f]{16}, .*other.ply now hashes to [0-9a-f]{16}\)" \
  "$tmp/t.aer" "" "$aer" info "$tmp/t.aer" --check-source "$tmp/other.ply"
new_out; check "info --json --check-source stale" "stale" "$tmp/t.aer" "" "$aer" info "$tmp/t.aer" --json --check-source "$tmp/other.ply"
[ -s "$tmp/stdout" ] && bad "a stale check printed info anyway" || ok
new_out; check "render --check-source stale" "stale: baked from another mesh" "$tmp/t.aer" "$out/x.png" \
  "$aer" render "$tmp/t.aer" -o "$out/x.png" --size 64x64 --check-source "$tmp/other.ply"
new_out; check "render --check-source same" "$(render_expect ok)" "" "$out/x.png" \
  "$aer" render "$tmp/t.aer" -o "$out/x.png" --size 64x64 --frames 1 --check-source "$tmp/t.ply"
new_out; check "info --check-source on a mesh" "is a mesh, not a .aer" "$tmp/t.ply" "" "$aer" info "$tmp/t.ply" --check-source "$tmp/t.ply"
new_out; check "info --check-source missing mesh" "no such file" "$tmp/gone.ply" "" "$aer" info "$tmp/t.aer" --check-source "$tmp/gone.ply"

# --- outputs that cannot be written ----------------------------------------------------------
one=$corpus/one_triangle.obj
dem=$src/tests/data/dem/srtm1-wuerzburg-int16.tif
# outputs_fail LABEL REGEX DIR [--progress]: every writer into DIR fails cleanly. With
# --progress, before any work: the error is the first line on stderr, no step of loading, baking
# or drawing reported before it (a 10M-face bake used to find its missing folder after 15 s).
outputs_fail() {
  local label=$1 expect=$2 dir=$3
  local -a a=("$aer" ${4:-})
  check "bake into $label" "$expect" "$dir/x.aer" "" "${a[@]}" bake "$one" -o "$dir/x.aer"
  check "gen into $label" "$expect" "$dir/t.ply" "" "${a[@]}" gen terrain --faces 4000 -o "$dir/t.ply"
  check "debug-export into $label" "$expect" "$dir/p.ply" "" "${a[@]}" debug-export "$one" -o "$dir/p.ply"
  check "export into $label" "$expect" "$dir/e.ply" "" "${a[@]}" export "$one" -o "$dir/e.ply"
  if [ $gl -eq 1 ]; then
    check "render into $label" "$expect" "$dir/x.png" "" "${a[@]}" render "$one" -o "$dir/x.png" --size 64x64 --frames 1
    check "render --save-camera into $label" "$expect" "$dir/c.json" "" \
      "${a[@]}" render "$one" -o "$tmp/ok.png" --size 64x64 --frames 1 --save-camera "$dir/c.json"
    rm -f "$tmp/ok.png"
    check "compare into $label" "$expect" "$dir/g.png" "" "${a[@]}" compare "$one" -o "$dir/g.png" --size 32x32 --distances 3
    check "bench --json into $label" "$expect" "$dir/b.json" "" \
      "${a[@]}" bench "$one" --frames 1 --repeats 1 --size 32x32 --json "$dir/b.json"
  fi
  # A PNG map's world file and .prj go first (removed again if the PNG fails): either is named.
  check "map into $label" "$expect" "$dir/m." "" "${a[@]}" map "$dem" -o "$dir/m.png"
  check "map (GeoTIFF) into $label" "$expect" "$dir/m.tif" "" "${a[@]}" map "$dem" -o "$dir/m.tif"
}
outputs_fail "a missing folder" "does not exist" "$tmp/nodir" --progress
[ ! -e "$tmp/nodir" ] && ok || bad "a missing output folder was created"
# eval --save-images checks before any work that it can make its folder (with its parents): a file
# in the way is refused then, not after the images are drawn.
touch "$tmp/afile"
check "eval --save-images onto a file" "cannot make this folder" "$tmp/afile" "" \
  "$aer" --progress eval "$one" --save-images "$tmp/afile"
# And a bad input leaves no folder behind: it is made once the input has loaded.
check "eval --save-images of a bad input" "no end_header" "$corpus/no_end_header.ply" "" \
  "$aer" eval "$corpus/no_end_header.ply" --save-images "$tmp/evalimages/sub"
[ ! -e "$tmp/evalimages" ] && ok || bad "eval of a bad input left its --save-images folder"
mkdir "$tmp/outdir"
check "bake onto a directory" "is a directory" "$tmp/outdir" "" "$aer" bake "$one" -o "$tmp/outdir"
mkfifo "$tmp/fifo.png"
if [ $gl -eq 1 ]; then
  check "render onto a FIFO" "not a regular file" "$tmp/fifo.png" "" "$aer" render "$one" -o "$tmp/fifo.png" --size 64x64 --frames 1
fi
check "bake onto a FIFO" "not a regular file" "$tmp/fifo.png" "" "$aer" bake "$one" -o "$tmp/fifo.png"
[ -p "$tmp/fifo.png" ] && ok || bad "the FIFO was replaced"
# A file-size limit (ulimit -f, 8 KiB here) stops a write half way: an error, not a SIGXFSZ death
# that leaves the temporary file behind.
for cmd in bake export; do
  new_out
  ext=aer; [ $cmd = export ] && ext=ply
  check "$cmd under a file-size limit" "File too large" "$out/x.$ext" "$out/x.$ext" \
    bash -c 'ulimit -f 8 && exec "$0" "$1" "$2" -o "$3"' "$aer" "$cmd" "$tmp/t.ply" "$out/x.$ext"
done

# Read-only and full folders: tiny tmpfs mounts where permitted (root in CI; chmod does not stop
# root), a chmod 555 folder otherwise.
mount_tmpfs() {  # mount_tmpfs DIR OPTIONS
  mkdir -p "$1"
  mount -t tmpfs -o "$2" tmpfs "$1" 2>/dev/null || return 1
  mounts+=("$1")
}
if [ "$(id -u)" -ne 0 ]; then
  mkdir "$tmp/ro"
  chmod 555 "$tmp/ro"
  outputs_fail "a read-only folder" "ermission denied" "$tmp/ro" --progress
  [ -z "$(ls -A "$tmp/ro")" ] && ok || bad "a read-only folder got $(ls -A "$tmp/ro")"
  skip "full disk: needs root to mount a small tmpfs"
elif mount_tmpfs "$tmp/ro" ro,size=64k; then
  outputs_fail "a read-only file system" "Read-only file system" "$tmp/ro" --progress
  if mount_tmpfs "$tmp/full" size=64k; then
    # gen's PLY (about 100 kB) does not fit at all; then fill the rest and write small files.
    check "gen onto a small disk" "No space left on device" "$tmp/full/t.ply" "" \
      "$aer" gen terrain --faces 4000 -o "$tmp/full/t.ply"
    [ -z "$(ls -A "$tmp/full")" ] && ok || bad "a full disk kept $(ls -A "$tmp/full")"
    dd if=/dev/zero of="$tmp/full/fill" bs=4k 2>/dev/null
    outputs_fail "a full disk" "No space left on device" "$tmp/full"
    [ "$(ls -A "$tmp/full")" = fill ] && ok || bad "a full disk kept $(ls -A "$tmp/full" | tr '\n' ' ')"
  else
    skip "full disk: mount -t tmpfs not permitted"
  fi
else
  skip "read-only folder and full disk: mount -t tmpfs not permitted (root without CAP_SYS_ADMIN)"
fi

# --- no EGL, or no context -------------------------------------------------------------------
new_out
AER_EGL_LIBRARY=/nonexistent/libEGL.so.1 \
  check "render without libEGL" "libEGL.so.1 not found.*apt-get install" "" "$out/x.png" \
  "$aer" render "$one" -o "$out/x.png" --size 64x64
# libglvnd (Debian's libEGL) reads its vendor list from here; a missing file leaves no EGL driver.
if __EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent/vendor.json \
    "$aer" render "$one" -o "$tmp/egl-probe.png" --size 64x64 --frames 1 >/dev/null 2>&1; then
  skip "render without an EGL driver: this libEGL is not libglvnd"
else
  new_out
  __EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent/vendor.json \
    check "render without an EGL driver" "no OpenGL 4.5 context through EGL.*apt-get install" "" \
    "$out/x.png" "$aer" render "$one" -o "$out/x.png" --size 64x64
fi

echo "bad_input: $passed passed, $failed failed, $skipped skipped"
[ "$failed" -eq 0 ]
