#!/usr/bin/env bash
# End-to-end checks of the aer binary: exit codes, messages, outputs, determinism.
set -u
aer=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
passed=0 failed=0

ok() { passed=$((passed + 1)); }
bad() { echo "FAIL: $*"; failed=$((failed + 1)); }

# expect_error NAME PATTERN CMD...: exit status 1, stderr starts with "aer: " and matches PATTERN.
expect_error() {
  local name=$1 pattern=$2; shift 2
  "$@" >"$tmp/out" 2>"$tmp/err"
  local rc=$?
  if [ $rc -ne 1 ]; then bad "$name: exit $rc, expected 1"; return; fi
  if ! grep -q '^aer: ' "$tmp/err"; then bad "$name: stderr lacks 'aer: ': $(cat "$tmp/err")"; return; fi
  if ! grep -qE -e "$pattern" "$tmp/err"; then bad "$name: stderr '$(cat "$tmp/err")' lacks /$pattern/"; return; fi
  ok
}

expect_ok() {
  local name=$1; shift
  if "$@" >"$tmp/out" 2>"$tmp/err"; then ok; else bad "$name: exit $?: $(cat "$tmp/err")"; fi
}

# Generators: deterministic bytes, face counts, feature tags.
expect_ok "gen terrain" "$aer" gen terrain -o "$tmp/t1.ply" --faces 20000
expect_ok "gen terrain again" "$aer" gen terrain -o "$tmp/t2.ply" --faces 20000
cmp -s "$tmp/t1.ply" "$tmp/t2.ply" && ok || bad "gen terrain is not deterministic"
expect_ok "gen relief-sphere" "$aer" gen relief-sphere -o "$tmp/r.ply" --faces 20000

# info: JSON keys and values on the generated model.
expect_ok "info json" "$aer" info "$tmp/t1.ply" --json
faces=$(grep -o '"faces": [0-9]*' "$tmp/out" | head -1 | grep -o '[0-9]*$')
if [ -n "$faces" ] && [ "$faces" -ge 19600 ] && [ "$faces" -le 20400 ]; then ok; else bad "info faces '$faces' not within 2% of 20000"; fi
for key in vertices faces components boundary_edges non_manifold_edges degenerate_faces; do
  grep -q "\"$key\"" "$tmp/out" && ok || bad "info --json lacks mesh.$key"
done
expect_ok "info text" "$aer" info "$tmp/r.ply"
grep -q "components *1" "$tmp/out" && ok || bad "relief sphere is not one component: $(cat "$tmp/out")"
grep -q "boundary edges *0" "$tmp/out" && ok || bad "relief sphere has boundary edges"

# info: a model's own colours and textures (SPEC §11) and their memory; the .aer keeps them
# (version 9); --no-colour and --albedo draw the grey of a model without them.
appearance=$(cd "$(dirname "$0")" && pwd)/data/appearance
expect_ok "info appearance" "$aer" info "$appearance/TextureCoordinateTest.glb" --json
grep -q '"appearance"' "$tmp/out" && grep -q '"textured_faces": 8' "$tmp/out" && ok ||
  bad "info --json lacks the appearance: $(grep -A12 '"appearance"' "$tmp/out" | head -12)"
expect_ok "info appearance text" "$aer" info "$appearance/BoxVertexColors.glb"
grep -q "appearance *colours, no texture" "$tmp/out" && ok || bad "info text lacks the colours"
expect_ok "bake coloured" "$aer" bake "$appearance/VertexColorTest.glb" -o "$tmp/vc.aer" --up y
expect_ok "info coloured aer" "$aer" info "$tmp/vc.aer"
grep -q "format version 9" "$tmp/out" && grep -q "^  texture " "$tmp/out" && ok ||
  bad "the coloured bake is not version 9 with its textures: $(head -12 "$tmp/out")"
expect_ok "render colour" "$aer" render "$tmp/vc.aer" -o "$tmp/vc-colour.png" --size 64x48
expect_ok "render no colour" "$aer" render "$tmp/vc.aer" -o "$tmp/vc-grey.png" --size 64x48 --no-colour
expect_ok "render albedo" "$aer" render "$tmp/vc.aer" -o "$tmp/vc-albedo.png" --size 64x48 --albedo 1
cmp -s "$tmp/vc-grey.png" "$tmp/vc-albedo.png" && ok || bad "--albedo 1 differs from --no-colour"
cmp -s "$tmp/vc-grey.png" "$tmp/vc-colour.png" && bad "the colours change nothing" || ok

# info: the hierarchy's levels (SPEC §2.3) and smooth regions; debug-export colours patches.
expect_ok "info levels json" "$aer" info "$tmp/t1.ply" --json
for key in '"levels"' '"dominant_min"' '"dominant_max"' '"dominant_fraction"' '"mean_faces"' '"smooth_regions"'; do
  grep -q "$key" "$tmp/out" && ok || bad "info --json lacks $key"
done
levels=$(grep -c '"level":' "$tmp/out")
[ "$levels" -ge 4 ] && ok || bad "info --json lists $levels levels, expected at least 4 (the adaptive style)"
expect_ok "info paper levels json" "$aer" info "$tmp/t1.ply" --json --style paper
levels=$(grep -c '"level":' "$tmp/out")
[ "$levels" -eq 3 ] && ok || bad "info --json --style paper lists $levels levels, expected 3"
expect_ok "info levels table" "$aer" info "$tmp/t1.ply" --levels 2
grep -qE '^  2 +[0-9]+ +[0-9]+-[0-9]+' "$tmp/out" && ok || bad "info table lacks level 2: $(cat "$tmp/out")"
expect_ok "debug-export level" "$aer" debug-export "$tmp/t1.ply" --level 2 -o "$tmp/p2.ply"
head -c 400 "$tmp/p2.ply" | grep -qa "property uchar red" && ok || bad "debug-export PLY has no colours"
expect_ok "debug-export reload" "$aer" info "$tmp/p2.ply"
expect_ok "debug-export regions" "$aer" debug-export "$tmp/r.ply" --smooth-regions -o "$tmp/sr.ply"
grep -q "smooth regions" "$tmp/out" && ok || bad "debug-export --smooth-regions: $(cat "$tmp/out")"
expect_error "debug-export bad level" "level 7 does not exist" "$aer" debug-export "$tmp/t1.ply" --level 7 -o "$tmp/p7.ply"
[ ! -e "$tmp/p7.ply" ] && ok || bad "a failed debug-export left a file"
expect_error "info bad angle" "base-angle" "$aer" info "$tmp/t1.ply" --base-angle 95

# Bad input: a clear message naming the file, exit 1.
expect_error "missing file" "nope.ply.*(no such|not found|does not exist)" "$aer" info "$tmp/nope.ply"
mkdir "$tmp/dir.ply"
expect_error "directory" "dir.ply" "$aer" info "$tmp/dir.ply"
: >"$tmp/empty.ply"
expect_error "empty file" "empty.ply" "$aer" info "$tmp/empty.ply"
printf 'garbage\x00\x01\x02' >"$tmp/junk.xyz1"
expect_error "unknown format" "junk.xyz1" "$aer" info "$tmp/junk.xyz1"
# A PLY header line of no known keyword (Blender 2.47's banner) is skipped with a warning.
printf 'ply\nformat ascii 1.0\nCreated by Blender3D 247 - www.blender.org\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar uint vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n' > "$tmp/blender.ply"
expect_ok "ply banner" "$aer" info "$tmp/blender.ply"
grep -q "^aer: warning: .*blender.ply: PLY header line 3 skipped (unknown keyword 'Created')" "$tmp/err" && ok || bad "no warning for the PLY banner: $(cat "$tmp/err")"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n' >"$tmp/range.obj"
expect_error "index out of range" "range.obj" "$aer" info "$tmp/range.obj"
printf 'v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n' >"$tmp/nan.obj"
expect_error "nan coordinate" "nan.obj" "$aer" info "$tmp/nan.obj"
expect_error "unknown subcommand" "." "$aer" frobnicate
expect_error "bad option value" "." "$aer" gen terrain --faces banana -o "$tmp/x.ply"
expect_error "unwritable output" "nodir" "$aer" gen terrain --faces 5000 -o "$tmp/nodir/t.ply"
[ ! -e "$tmp/nodir" ] && ok || bad "unwritable output left something behind"
# bake: the generated terrain into a .aer, deterministic bytes, info on it, bad input.
expect_ok "bake terrain" "$aer" bake "$tmp/t1.ply" -o "$tmp/t1.aer"
grep -q "total" "$tmp/out" && ok || bad "bake prints no timing table: $(cat "$tmp/out")"
# Again at one thread and at two: the same bytes (the 20k terrain's shading runs in parallel
# only above 65536 vertices; the larger cases are AdaptiveShading.TheSameBytesWithOneThreadOrTwo).
expect_ok "bake terrain one thread" env OMP_NUM_THREADS=1 "$aer" bake "$tmp/t1.ply" -o "$tmp/t2.aer"
cmp -s "$tmp/t1.aer" "$tmp/t2.aer" && ok || bad "bake is not deterministic (one thread)"
expect_ok "bake terrain two threads" env OMP_NUM_THREADS=2 "$aer" bake "$tmp/t1.ply" -o "$tmp/t2.aer"
cmp -s "$tmp/t1.aer" "$tmp/t2.aer" && ok || bad "bake is not deterministic (two threads)"
expect_ok "bake json" "$aer" bake "$tmp/t1.ply" -o "$tmp/t3.aer" --json
for key in '"bake"' '"seconds"' '"total"' '"load"' '"write"' '"hierarchy"' '"lights"' '"shading"' \
           '"bytes_per_face"' '"shading_bytes"' '"file_bytes"' '"levels"' '"dominant_min"' \
           '"exposure"' '"shadow_fraction"'; do
  grep -q "$key" "$tmp/out" && ok || bad "bake --json lacks $key"
done
cmp -s "$tmp/t1.aer" "$tmp/t3.aer" && ok || bad "bake --json wrote other bytes"
expect_ok "bake options" "$aer" bake "$tmp/r.ply" -o "$tmp/r.aer" --style paper --zenith 60 --levels 2 --seed 3 \
  --key-light 0,1,0 --base-angle 12 --level-angle 20 --smooth-angle 8
expect_ok "info aer" "$aer" info "$tmp/t1.aer"
grep -q "format version 7" "$tmp/out" && ok || bad "info on .aer lacks the format version: $(cat "$tmp/out")"
grep -q "style adaptive" "$tmp/out" && ok || bad "info on .aer lacks the style: $(cat "$tmp/out")"
grep -qE "levels per vertex, [0-9.]+ bytes per face" "$tmp/out" && ok || bad "info on .aer lacks the sizes"
expect_ok "info paper aer" "$aer" info "$tmp/r.aer"
grep -q "levels per face, 2.00 bytes per face" "$tmp/out" && ok || bad "info on a paper .aer lacks the sizes: $(cat "$tmp/out")"
# Each style refuses the options of the other, naming the style that has them.
expect_error "adaptive --level-angle" "--level-angle: not used by the adaptive style [(]--style paper uses it[)]" \
  "$aer" bake "$tmp/t1.ply" -o "$tmp/x.aer" --level-angle 20
expect_error "paper --tone-floor" "--tone-floor: not used by the paper style [(]--style adaptive uses it[)]" \
  "$aer" bake "$tmp/t1.ply" -o "$tmp/x.aer" --style paper --tone-floor 0.1
expect_error "bad style" "--style: \"cubist\" is not" "$aer" bake "$tmp/t1.ply" -o "$tmp/x.aer" --style cubist
expect_error "bad tone" "--tone-floor/--tone-mid: the adaptive tone needs 0 <= floor < mid < 1" \
  "$aer" bake "$tmp/t1.ply" -o "$tmp/x.aer" --tone-floor 0.8
expect_error "bad top patches" "--top-patches: must be 4..64, got 2" \
  "$aer" bake "$tmp/t1.ply" -o "$tmp/x.aer" --top-patches 2
expect_ok "bake adaptive options" "$aer" bake "$tmp/t1.ply" -o "$tmp/ta.aer" --tone-floor 0.1 --tone-mid 0.6 \
  --contrast 3 --contrast-top 5 --base-faces 16 --top-patches 8 --json
tr -d ' \n' <"$tmp/out" | grep -q '"tone_floor":0.1,' && ok || bad "bake --tone-floor: not in the JSON params: $(cat "$tmp/out")"
cmp -s "$tmp/ta.aer" "$tmp/t1.aer" && bad "the adaptive options changed nothing" || ok
cp "$tmp/r.aer" "$tmp/r.bin"
expect_ok "info aer json, by magic" "$aer" info "$tmp/r.bin" --json
grep -q '"zenith_deg": 60' "$tmp/out" && ok || bad "info --json on .aer lacks the zenith: $(cat "$tmp/out")"
grep -q '"format_version": 3' "$tmp/out" && ok || bad "info --json on .aer lacks format_version"
head -c 1000 "$tmp/t1.aer" >"$tmp/cut.aer"
expect_error "truncated aer" "cut.aer: truncated" "$aer" info "$tmp/cut.aer"
cp "$tmp/t1.aer" "$tmp/flip.aer"
printf '\xff' | dd of="$tmp/flip.aer" bs=1 seek=5000 conv=notrunc 2>/dev/null
expect_error "corrupted aer" "flip.aer: corrupted \(checksum mismatch\)" "$aer" info "$tmp/flip.aer"
expect_error "bake an aer" "t1.aer.*already" "$aer" bake "$tmp/t1.aer" -o "$tmp/x.aer"
expect_error "bad zenith" "--zenith: must be in [(]0, 90[)]" "$aer" bake "$tmp/t1.ply" -o "$tmp/x.aer" --zenith 90
expect_error "bad levels" "--levels: must be 1..8" "$aer" bake "$tmp/t1.ply" -o "$tmp/x.aer" --levels 9
expect_error "bad base angle" "--base-angle: must be in" "$aer" bake "$tmp/t1.ply" -o "$tmp/x.aer" --base-angle 0
expect_error "bad key light" "[-]-key-light: expected three" "$aer" bake "$tmp/t1.ply" -o "$tmp/x.aer" --key-light 1,2
expect_error "zero key light" "--key-light: must be a finite non-zero" "$aer" bake "$tmp/t1.ply" -o "$tmp/x.aer" --key-light 0,0,0
expect_error "bake missing mesh" "nope.ply" "$aer" bake "$tmp/nope.ply" -o "$tmp/x.aer"
expect_error "bake unwritable" "nodir" "$aer" bake "$tmp/t1.ply" -o "$tmp/nodir/x.aer"
[ ! -e "$tmp/x.aer" ] && ok || bad "a failed bake left $tmp/x.aer"
# Optional cast shadows: deterministic where built in (Embree), a clear message where not.
# The paper style's only.
expect_error "adaptive cast shadows" "--cast-shadows: not used by the adaptive style" \
  "$aer" bake "$tmp/t1.ply" -o "$tmp/x.aer" --cast-shadows
expect_ok "bake paper" "$aer" bake "$tmp/t1.ply" -o "$tmp/tp.aer" --style paper --json
grep -q '"bytes_per_face": 3' "$tmp/out" && ok || bad "bake --style paper --json: not 3 bytes per face"
if "$aer" bake "$tmp/t1.ply" -o "$tmp/c1.aer" --style paper --cast-shadows >"$tmp/out" 2>"$tmp/err"; then
  expect_ok "bake cast shadows again" env OMP_NUM_THREADS=1 "$aer" bake "$tmp/t1.ply" -o "$tmp/c2.aer" --style paper --cast-shadows
  cmp -s "$tmp/c1.aer" "$tmp/c2.aer" && ok || bad "bake --cast-shadows is not deterministic"
  cmp -s "$tmp/c1.aer" "$tmp/tp.aer" && bad "--cast-shadows changed nothing" || ok
else
  grep -q "cast shadows are not built in" "$tmp/err" && ok || bad "bake --cast-shadows: $(cat "$tmp/err")"
fi

# render: PNGs of the right size, one per distance, cameras that reproduce, JSON, errors.
# png_size FILE: "WIDTHxHEIGHT" from the IHDR when FILE starts with the PNG signature, else "bad".
png_size() {
  local sig
  sig=$(od -An -tx1 -N8 "$1" 2>/dev/null | tr -d ' \n')
  if [ "$sig" != "89504e470d0a1a0a" ]; then echo bad; return; fi
  local b
  read -r -a b <<<"$(od -An -tu1 -j16 -N8 "$1")"
  echo "$(((b[0] << 24) | (b[1] << 16) | (b[2] << 8) | b[3]))x$(((b[4] << 24) | (b[5] << 16) | (b[6] << 8) | b[7]))"
}
# json_block KEY: the lines of the top-level object KEY in $tmp/out (nlohmann's dump(2) layout).
json_block() { awk -v key="  \"$1\": {" '$0 == key {on = 1; next} on && /^  }/ {exit} on' "$tmp/out"; }
expect_ok "render mesh" "$aer" render "$tmp/t1.ply" -o "$tmp/m.png" --size 256x256
[ "$(png_size "$tmp/m.png")" = "256x256" ] && ok || bad "render: $tmp/m.png is not a 256x256 PNG: $(png_size "$tmp/m.png")"
expect_ok "render wide" "$aer" render "$tmp/t1.aer" -o "$tmp/wide.png" --size 320x200 --method lambert
[ "$(png_size "$tmp/wide.png")" = "320x200" ] && ok || bad "render: wide.png is $(png_size "$tmp/wide.png"), not 320x200"
# A mesh baked on the fly and its .aer (same default parameters) give the same bytes.
expect_ok "render aer" "$aer" render "$tmp/t1.aer" -o "$tmp/a.png" --size 256x256
cmp -s "$tmp/m.png" "$tmp/a.png" && ok || bad "render of the mesh and of its .aer differ"
expect_ok "render distances" "$aer" render "$tmp/t1.ply" -o "$tmp/md.png" --size 256x256 --distances 1.5,3
expect_ok "render aer distances" "$aer" render "$tmp/t1.aer" -o "$tmp/ad.png" --size 256x256 --distances 1.5,3
for d in 1.5 3; do
  [ "$(png_size "$tmp/md-d$d.png")" = "256x256" ] && ok || bad "--distances 1.5,3 did not write md-d$d.png"
  cmp -s "$tmp/md-d$d.png" "$tmp/ad-d$d.png" && ok || bad "render of the mesh and of its .aer differ at distance $d"
done
cmp -s "$tmp/md-d1.5.png" "$tmp/md-d3.png" && bad "distances 1.5 and 3 gave the same image" || ok
# A saved camera reproduces the orbit render byte for byte.
expect_ok "render save camera" "$aer" render "$tmp/t1.aer" -o "$tmp/orbit.png" --size 256x256 \
  --azimuth 70 --elevation 45 --distance 2 --save-camera "$tmp/cam.json"
[ -s "$tmp/cam.json" ] && ok || bad "--save-camera wrote nothing"
expect_ok "render camera file" "$aer" render "$tmp/t1.aer" -o "$tmp/again.png" --size 256x256 --camera "$tmp/cam.json"
cmp -s "$tmp/orbit.png" "$tmp/again.png" && ok || bad "--camera cam.json does not reproduce the orbit render"
cmp -s "$tmp/orbit.png" "$tmp/a.png" && bad "--azimuth/--elevation/--distance changed nothing" || ok
expect_ok "render json" "$aer" render "$tmp/t1.aer" -o "$tmp/j.png" --size 256x256 --json
json_block weights | grep -qE '^    "levels": \[' && ok || bad "render --json lacks weights.levels: $(cat "$tmp/out")"
json_block weights | grep -qE '^    "view": [0-9]' && ok || bad "render --json lacks weights.view"
json_block projected_area | grep -qE '^    "levels": \[' && ok || bad "render --json lacks projected_area.levels"
json_block projected_area | grep -qE '^    "view": [0-9]' && ok || bad "render --json lacks projected_area.view"
grep -qE '^  "frame_ms": [0-9]' "$tmp/out" && ok || bad "render --json lacks frame_ms"
cmp -s "$tmp/j.png" "$tmp/a.png" && ok || bad "render --json wrote another image"
expect_error "render bad size" "--size: \"256\" is not WIDTHxHEIGHT" "$aer" render "$tmp/t1.aer" -o "$tmp/x.png" --size 256
expect_error "render zero size" "--size" "$aer" render "$tmp/t1.aer" -o "$tmp/x.png" --size 0x256
expect_error "render unknown method" "unknown method \"phong\"" "$aer" render "$tmp/t1.aer" -o "$tmp/x.png" --method phong
expect_error "render missing input" "nope.ply" "$aer" render "$tmp/nope.ply" -o "$tmp/x.png"
expect_error "render unwritable" "nodir" "$aer" render "$tmp/t1.aer" -o "$tmp/nodir/x.png" --size 64x64
[ ! -e "$tmp/nodir" ] && ok || bad "an unwritable render output left something behind"
[ ! -e "$tmp/x.png" ] && ok || bad "a failed render left $tmp/x.png"

# bench (paper Table 1): a small generated model, every method, JSON keys, the Markdown table.
expect_ok "gen bench model" "$aer" gen terrain -o "$tmp/bench-terrain.ply" --faces 5000
expect_ok "bench json" "$aer" bench "$tmp/bench-terrain.ply" --frames 5 --size 128x128 --repeats 2 --json "$tmp/bench.json"
grep -qE '^      "name": "bench-terrain",?$' "$tmp/bench.json" && ok || bad "bench --json lacks models[].name: $(head -c 600 "$tmp/bench.json")"
grep -qE '^      "faces": [0-9]+,?$' "$tmp/bench.json" && ok || bad "bench --json lacks models[].faces"
for method in lambert aer exaggerated radiance-scaling; do
  grep -qE "^        \"$method\": \{" "$tmp/bench.json" && ok || bad "bench --json lacks models[].methods.$method"
done
sed -n '/^      "methods": {/,/^      },*$/p' "$tmp/bench.json" >"$tmp/bench-methods.json"
for key in precompute_s precompute_bytes fps; do
  n=$(grep -cE "^          \"$key\": [0-9]" "$tmp/bench-methods.json")
  [ "$n" -eq 4 ] && ok || bad "bench --json has $key for $n of 4 methods"
done
grep -qE '^          "file_bytes": [0-9]' "$tmp/bench.json" && ok || bad "bench --json lacks methods.aer.file_bytes"
grep -q "bench-terrain.ply: 5000 faces" "$tmp/out" && ok || bad "bench prints no table: $(cat "$tmp/out")"
expect_ok "bench markdown" "$aer" bench "$tmp/bench-terrain.ply" --frames 2 --size 64x64 --repeats 1 --methods aer,lambert --markdown
grep -q '^| frame rate aer / lambert |' "$tmp/out" && ok || bad "bench --markdown lacks the ratios: $(cat "$tmp/out")"
grep -q '^| precompute time (s) | [0-9.]* | – | – | – | 2.5 | 6.2 | – |$' "$tmp/out" && ok || bad "bench --markdown lacks the paper's figures: $(cat "$tmp/out")"
expect_error "bench zero frames" "--frames" "$aer" bench "$tmp/bench-terrain.ply" --frames 0
expect_error "bench missing input" "nope.ply" "$aer" bench "$tmp/nope.ply"
expect_error "bench unknown method" "unknown method" "$aer" bench "$tmp/bench-terrain.ply" --methods phong

# methods (SPEC §6): every method through render --method, their options, and compare's grid.
for method in lambert aer exaggerated radiance-scaling; do
  expect_ok "render method $method" "$aer" render "$tmp/t1.aer" -o "$tmp/method-$method.png" --size 128x96 --method "$method" --json
  [ "$(png_size "$tmp/method-$method.png")" = "128x96" ] && ok || bad "render --method $method: $(png_size "$tmp/method-$method.png")"
  grep -qE "^  \"method\": \"$method\",?$" "$tmp/out" && ok || bad "render --json --method $method lacks its method"
  grep -qE '^  "precompute_s": [0-9]' "$tmp/out" && ok || bad "render --json --method $method lacks precompute_s"
  if [ "$method" = exaggerated ]; then
    grep -qE '^  "precompute_bytes": [1-9][0-9]*,?$' "$tmp/out" && ok || bad "render --json: exaggerated precompute_bytes is not positive"
  else
    grep -qE '^  "precompute_bytes": 0,?$' "$tmp/out" && ok || bad "render --json: $method precompute_bytes is not 0"
  fi
done
for a in lambert aer exaggerated; do
  for b in aer exaggerated radiance-scaling; do
    [ "$a" = "$b" ] && continue
    cmp -s "$tmp/method-$a.png" "$tmp/method-$b.png" && bad "render --method $a and $b give the same image" || ok
  done
done
expect_ok "render es options" "$aer" render "$tmp/t1.aer" -o "$tmp/es.png" --size 128x96 --method exaggerated \
  --es-contrast 5 --es-scales 4 --es-falloff 0.5 --es-light-angle 30 --json
grep -qE '^      "scales": 4,?$' "$tmp/out" && ok || bad "render --json lacks method_params.exaggerated.scales 4"
cmp -s "$tmp/es.png" "$tmp/method-exaggerated.png" && bad "--es-* options changed nothing" || ok
expect_ok "render rs options" "$aer" render "$tmp/t1.aer" -o "$tmp/rs.png" --size 128x96 --method radiance-scaling \
  --rs-enhancement 1 --rs-invert
cmp -s "$tmp/rs.png" "$tmp/method-radiance-scaling.png" && bad "--rs-* options changed nothing" || ok
expect_error "render rs enhancement range" "--rs-enhancement" "$aer" render "$tmp/t1.aer" -o "$tmp/x.png" --method radiance-scaling --rs-enhancement 2
expect_error "render es scales range" "--es-scales" "$aer" render "$tmp/t1.aer" -o "$tmp/x.png" --method exaggerated --es-scales 40
# compare: rows = methods, columns = distances; width = 4 + C (W + 4), height = 24 + R (22 + H) + 4.
expect_ok "compare" "$aer" compare "$tmp/t1.aer" -o "$tmp/grid.png" --size 96x64 --distances 1.5,3,6 --json
[ "$(png_size "$tmp/grid.png")" = "304x372" ] && ok || bad "compare: grid.png is $(png_size "$tmp/grid.png"), not 304x372"
grep -qE '^  "cells": \[' "$tmp/out" && ok || bad "compare --json lacks cells: $(head -c 400 "$tmp/out")"
[ "$(grep -cE '^      "method": ' "$tmp/out")" -eq 12 ] && ok || bad "compare --json does not list 12 cells"
expect_ok "compare mesh subset" "$aer" compare "$tmp/t1.ply" -o "$tmp/grid2.png" --size 64x64 --distances 2 \
  --methods radiance-scaling,lambert --azimuth 60 --elevation 45
[ "$(png_size "$tmp/grid2.png")" = "72x200" ] && ok || bad "compare: grid2.png is $(png_size "$tmp/grid2.png"), not 72x200"
expect_error "compare unknown method" "unknown method \"phong\"" "$aer" compare "$tmp/t1.aer" -o "$tmp/x.png" --methods lambert,phong
expect_error "compare repeated method" "aer is listed twice" "$aer" compare "$tmp/t1.aer" -o "$tmp/x.png" --methods aer,aer
expect_error "compare bad size" "--size" "$aer" compare "$tmp/t1.aer" -o "$tmp/x.png" --size 0x5
expect_error "compare unwritable" "nodir" "$aer" compare "$tmp/t1.aer" -o "$tmp/nodir/x.png" --size 32x32 --distances 3
[ ! -e "$tmp/x.png" ] && ok || bad "a failed compare left $tmp/x.png"
# compare --camera: saved cameras as columns, labelled by file name. A camera saved from the orbit
# at distance 2, in a file named "distance 2.json", gives the very grid of --distances 2.
expect_ok "render save camera" "$aer" render "$tmp/t1.aer" -o "$tmp/c.png" --size 32x32 --distance 2 \
  --save-camera "$tmp/distance 2.json"
expect_ok "compare camera" "$aer" compare "$tmp/t1.aer" -o "$tmp/gc.png" --size 64x48 --methods lambert,aer \
  --camera "$tmp/distance 2.json"
expect_ok "compare orbit" "$aer" compare "$tmp/t1.aer" -o "$tmp/go.png" --size 64x48 --methods lambert,aer --distances 2
cmp -s "$tmp/gc.png" "$tmp/go.png" && ok || bad "compare --camera differs from the orbit it was saved from"
expect_ok "compare two cameras" "$aer" compare "$tmp/t1.aer" -o "$tmp/g2.png" --size 64x48 --methods aer \
  --camera "$tmp/distance 2.json,$tmp/distance 2.json" --json
[ "$(png_size "$tmp/g2.png")" = "140x98" ] && ok || bad "compare two cameras: $(png_size "$tmp/g2.png"), not 140x98"
grep -q '"cameras"' "$tmp/out" && ok || bad "compare --camera --json lacks cameras"
expect_error "compare camera and distances" "excludes" "$aer" compare "$tmp/t1.aer" -o "$tmp/x.png" \
  --camera "$tmp/distance 2.json" --distances 1,2
expect_error "compare missing camera" "nothere.json" "$aer" compare "$tmp/t1.aer" -o "$tmp/x.png" --camera "$tmp/nothere.json"
# No command writes over one of its inputs, however it is named; the input is left as it was.
cp "$tmp/t1.ply" "$tmp/keep.ply"; cp "$tmp/t1.aer" "$tmp/keep.aer"; ln -sf "$tmp/keep.aer" "$tmp/link.aer"
expect_error "bake onto its mesh" "keep.ply: is the input of this command" "$aer" bake "$tmp/keep.ply" -o "$tmp/keep.ply"
expect_error "render onto its bake" "is the input of this command" "$aer" render "$tmp/keep.aer" -o "$tmp/keep.aer"
expect_error "render onto a link to its bake" "link.aer: is .*keep.aer, an input" "$aer" render "$tmp/keep.aer" -o "$tmp/link.aer"
expect_error "render another path" "an input of this command" "$aer" render "$tmp/keep.aer" -o "$tmp/../$(basename "$tmp")/keep.aer"
cp "$tmp/t1.aer" "$tmp/k-d2.aer"  # render -o k.aer --distances 2 writes k-d2.aer
expect_error "render distances onto its bake" "the input of this command" "$aer" render "$tmp/k-d2.aer" -o "$tmp/k.aer" --distances 2,3
cmp -s "$tmp/k-d2.aer" "$tmp/t1.aer" && [ ! -e "$tmp/k-d3.aer" ] && ok || bad "render --distances wrote before refusing"
expect_error "save camera onto the bake" "an input of this command|the input of this command" "$aer" render "$tmp/keep.aer" -o "$tmp/x.png" --save-camera "$tmp/keep.aer"
expect_error "compare onto its bake" "the input of this command" "$aer" compare "$tmp/keep.aer" -o "$tmp/keep.aer"
expect_error "export onto its mesh" "the input of this command" "$aer" export "$tmp/keep.ply" -o "$tmp/keep.ply"
expect_error "debug-export onto its mesh" "the input of this command" "$aer" debug-export "$tmp/keep.ply" -o "$tmp/keep.ply"
cmp -s "$tmp/keep.ply" "$tmp/t1.ply" && cmp -s "$tmp/keep.aer" "$tmp/t1.aer" && ok || bad "a refused command changed its input"
[ ! -e "$tmp/x.png" ] && ok || bad "a refused render wrote its image"
# Outputs in the format their extension names: PNG or JPEG images, PLY meshes; others refused.
expect_ok "render jpeg" "$aer" render "$tmp/t1.aer" -o "$tmp/shot.JPG" --size 48x32
[ "$(head -c 3 "$tmp/shot.JPG" | od -An -tx1 | tr -d ' \n')" = "ffd8ff" ] && ok || bad "render -o .JPG did not write JPEG"
expect_ok "compare jpeg" "$aer" compare "$tmp/t1.aer" -o "$tmp/grid.jpeg" --size 32x32 --methods aer --distances 2
[ "$(head -c 3 "$tmp/grid.jpeg" | od -An -tx1 | tr -d ' \n')" = "ffd8ff" ] && ok || bad "compare -o .jpeg did not write JPEG"
expect_error "render tga" "aer writes images as PNG [(].png[)] or JPEG [(].jpg, .jpeg[)], not '.tga'" "$aer" render "$tmp/t1.aer" -o "$tmp/x.tga"
expect_error "render no extension" "not a name without an extension" "$aer" render "$tmp/t1.aer" -o "$tmp/x"
expect_error "export off" "aer export writes .ply [(]colours[)], .glb [(]glTF[)] or .html [(]web viewer[)], not '.off'" "$aer" export "$tmp/t1.aer" -o "$tmp/x.off"
expect_error "gen obj" "aer writes meshes as PLY" "$aer" gen terrain -o "$tmp/x.obj"
expect_error "debug-export stl" "aer writes meshes as PLY" "$aer" debug-export "$tmp/t1.ply" -o "$tmp/x.stl"
[ ! -e "$tmp/x.tga" ] && [ ! -e "$tmp/x.off" ] && [ ! -e "$tmp/x.obj" ] && ok || bad "a refused output was written"
# Ranges read as a person writes them (not CLI11's 309-digit largest double).
expect_error "negative distance" "^aer: --distance: must be a positive number, got -1$" "$aer" render "$tmp/t1.aer" -o "$tmp/x.png" --distance -1
[ "$(wc -c < "$tmp/err")" -lt 80 ] && ok || bad "the --distance message is long: $(cat "$tmp/err")"
expect_error "fov range" "^aer: --fov: must be in \[1, 179\], got 200$" "$aer" render "$tmp/t1.aer" -o "$tmp/x.png" --fov 200
expect_error "ssaa range" "must be in \[1, 8\], got 9" "$aer" compare "$tmp/t1.aer" -o "$tmp/x.png" --ssaa 9
# compare --styles: the aer row once per style, each from its own bake of the same mesh (a .aer
# input's other style is baked from its mesh with that style's defaults).
expect_ok "compare styles" "$aer" compare "$tmp/t1.aer" -o "$tmp/gs.png" --size 64x48 --methods lambert,aer --distances 2 \
  --styles adaptive,paper --json
[ "$(png_size "$tmp/gs.png")" = "72x238" ] && ok || bad "compare --styles: $(png_size "$tmp/gs.png"), not 72x238 (3 rows)"
tr -d ' \n' < "$tmp/out" | grep -q '"styles":\["adaptive","paper"\]' && ok || bad "compare --styles --json lacks the styles"
expect_ok "compare paper from mesh" "$aer" compare "$tmp/t1.ply" -o "$tmp/gp1.png" --size 64x48 --methods aer --distances 2 --styles paper
expect_ok "compare paper from aer" "$aer" compare "$tmp/t1.aer" -o "$tmp/gp2.png" --size 64x48 --methods aer --distances 2 --styles paper
expect_ok "compare paper bake" "$aer" compare "$tmp/tp.aer" -o "$tmp/gp3.png" --size 64x48 --methods aer --distances 2 --styles paper
cmp -s "$tmp/gp1.png" "$tmp/gp2.png" && cmp -s "$tmp/gp1.png" "$tmp/gp3.png" && ok || bad "compare --styles paper differs between a mesh, an adaptive .aer and a paper .aer"
expect_ok "compare adaptive from paper" "$aer" compare "$tmp/tp.aer" -o "$tmp/ga.png" --size 64x48 --methods aer --distances 2 --styles adaptive
cmp -s "$tmp/ga.png" "$tmp/gp3.png" && bad "compare --styles adaptive drew the paper style" || ok
expect_error "compare styles twice" "paper is listed twice" "$aer" compare "$tmp/t1.aer" -o "$tmp/x.png" --styles paper,paper
expect_error "compare unknown style" "unknown style" "$aer" compare "$tmp/t1.aer" -o "$tmp/x.png" --styles adaptive,phong
expect_error "compare style and styles" "excludes" "$aer" compare "$tmp/t1.ply" -o "$tmp/x.png" --styles paper --style paper
# compare --weight / --view-floor reach aer's blend: log differs from linear, floor 0 is the default.
expect_ok "compare log" "$aer" compare "$tmp/t1.aer" -o "$tmp/gl.png" --size 64x48 --methods lambert,aer --distances 2 --weight log
cmp -s "$tmp/gl.png" "$tmp/go.png" && bad "compare --weight log drew the linear blend" || ok
expect_ok "compare floor 0" "$aer" compare "$tmp/t1.aer" -o "$tmp/gf.png" --size 64x48 --methods lambert,aer --distances 2 --view-floor 0
cmp -s "$tmp/gf.png" "$tmp/go.png" && ok || bad "compare --view-floor 0 differs from the default"
expect_error "compare bad weight" "not default, linear, log, band or resolve" "$aer" compare "$tmp/t1.aer" -o "$tmp/x.png" --weight cubic
[ ! -e "$tmp/x.png" ] && ok || bad "a failed compare left $tmp/x.png"
# --smooth-rule: stored in the .aer, reported, and it changes the shading (not the mesh).
expect_ok "bake smooth off" "$aer" bake "$tmp/t1.ply" -o "$tmp/off.aer" --style paper --smooth-rule off --json
grep -q '"smooth_rule": "off"' "$tmp/out" && ok || bad "bake --smooth-rule off: not in the JSON params"
expect_ok "info smooth off" "$aer" info "$tmp/off.aer"
grep -q "smooth rule off" "$tmp/out" && ok || bad "info does not report the smooth rule: $(cat "$tmp/out")"
expect_ok "render smooth off" "$aer" render "$tmp/off.aer" -o "$tmp/off.png" --size 96x64
expect_ok "render smooth region" "$aer" render "$tmp/tp.aer" -o "$tmp/region.png" --size 96x64
cmp -s "$tmp/off.png" "$tmp/region.png" && bad "--smooth-rule off drew the region rule" || ok
expect_error "bake bad smooth rule" "--smooth-rule: \"global\" is not region, local or off" \
  "$aer" bake "$tmp/t1.ply" -o "$tmp/x.aer" --style paper --smooth-rule global
[ ! -e "$tmp/x.aer" ] && ok || bad "a failed bake left $tmp/x.aer"

# --up: the orbit's up axis and, for a bake, the default key light (SPEC §3.1 up-left-front).
expect_ok "bake up y" "$aer" bake "$tmp/t1.ply" -o "$tmp/up.aer" --up y --json
tr -d ' \n' <"$tmp/out" | grep -q '"key_light":\[-1.0,2.0,1.0\]' && ok || bad "bake --up y: key light not -1,2,1"
expect_ok "bake up y key" "$aer" bake "$tmp/t1.ply" -o "$tmp/upk.aer" --up y --key-light 1,0,0 --json
tr -d ' \n' <"$tmp/out" | grep -q '"key_light":\[1.0,0.0,0.0\]' && ok || bad "bake --key-light does not win over --up"
expect_ok "render up y mesh" "$aer" render "$tmp/t1.ply" -o "$tmp/up-m.png" --size 96x64 --up y
expect_ok "render up y aer" "$aer" render "$tmp/up.aer" -o "$tmp/up-a.png" --size 96x64 --up y
cmp -s "$tmp/up-m.png" "$tmp/up-a.png" && ok || bad "render --up y of a mesh differs from bake --up y then render"
expect_ok "render up z" "$aer" render "$tmp/t1.ply" -o "$tmp/up-z.png" --size 96x64
cmp -s "$tmp/up-m.png" "$tmp/up-z.png" && bad "render --up y drew the z-up view" || ok
for cmd in render compare export; do
  expect_error "$cmd bad up" "--up: up axis \"w\" is not one of" "$aer" $cmd "$tmp/t1.aer" -o "$tmp/x.$([ $cmd = export ] && echo ply || echo png)" --up w
done
expect_error "eval bad up" "--up: up axis \"w\" is not one of" "$aer" eval "$tmp/t1.aer" --up w
expect_error "bake bad up" "--up: up axis \"-q\"" "$aer" bake "$tmp/t1.ply" -o "$tmp/x.aer" --up=-q
expect_ok "export up y" "$aer" export "$tmp/up.aer" -o "$tmp/up.ply" --up y
expect_ok "compare up y" "$aer" compare "$tmp/up.aer" -o "$tmp/up-grid.png" --size 32x32 --distances 3 --methods aer --up y
# The .aer remembers its up axis (format version 5 on): every command orbits about it without --up,
# and an explicit --up still wins.
expect_ok "info up y" "$aer" info "$tmp/up.aer" --json
tr -d ' \n' <"$tmp/out" | grep -q '"format_version":7' && ok || bad "bake --up y: not format version 7"
tr -d ' \n' <"$tmp/out" | grep -q '"up":"y"' && ok || bad "info of a bake --up y does not say up y"
expect_ok "render stored up" "$aer" render "$tmp/up.aer" -o "$tmp/up-s.png" --size 96x64
cmp -s "$tmp/up-m.png" "$tmp/up-s.png" && ok || bad "render of a .aer baked --up y ignored its stored up"
expect_ok "render up overrides" "$aer" render "$tmp/up.aer" -o "$tmp/up-o.png" --size 96x64 --up z
cmp -s "$tmp/up-s.png" "$tmp/up-o.png" && bad "an explicit --up z did not win over the stored up" || ok
for style in adaptive paper; do
  expect_ok "bake up y $style" "$aer" bake "$tmp/t1.ply" -o "$tmp/up-$style.aer" --up y --style $style
  expect_ok "compare stored up $style" "$aer" compare "$tmp/up-$style.aer" -o "$tmp/up-gs.png" --size 32x32 \
    --distances 3 --methods aer
  expect_ok "compare given up $style" "$aer" compare "$tmp/up-$style.aer" -o "$tmp/up-gg.png" --size 32x32 \
    --distances 3 --methods aer --up y
  cmp -s "$tmp/up-gs.png" "$tmp/up-gg.png" && ok || bad "compare of a $style .aer baked --up y ignored its up"
  expect_ok "export stored up $style" "$aer" export "$tmp/up-$style.aer" -o "$tmp/up-es.ply" --size 64x64
  expect_ok "export given up $style" "$aer" export "$tmp/up-$style.aer" -o "$tmp/up-eg.ply" --size 64x64 --up y
  cmp -s "$tmp/up-es.ply" "$tmp/up-eg.ply" && ok || bad "export of a $style .aer baked --up y ignored its up"
done
"$aer" info "$tmp/up-paper.aer" | grep -q "format version 7" && ok || bad "a paper bake --up y is not version 7"
"$aer" info "$tmp/tp.aer" | grep -q "format version 3" && ok || bad "a paper bake about z is not version 3"
# A version 4 file (written before the up axis was stored) still reads, as up z.
v4="$(dirname "$0")/data/compat/relief-sphere-4k-v4.aer"
expect_ok "info v4" "$aer" info "$v4" --json
tr -d ' \n' <"$tmp/out" | grep -q '"format_version":4' && ok || bad "the version 4 file does not say version 4"
tr -d ' \n' <"$tmp/out" | grep -q '"up":"z"' && ok || bad "the version 4 file does not read as up z"
expect_ok "render v4" "$aer" render "$v4" -o "$tmp/v4.png" --size 64x64

# Housekeeping of issue 17: options that do not apply are errors; one set of limits, in --help.
expect_error "info aer with bake option" "^aer: --base-angle: .* is baked already" "$aer" info "$tmp/t1.aer" --base-angle 12
expect_error "bad weight" '^aer: --weight: "cubic" is not default, linear, log, band or resolve$' "$aer" render "$tmp/t1.aer" -o "$tmp/x.png" --weight cubic
expect_error "bench warmup 0" "^aer: --warmup: must be in \[1, 1000000\], got 0$" "$aer" bench "$tmp/t1.aer" --warmup 0
expect_ok "gen smallest terrain" "$aer" gen terrain --faces 2 -o "$tmp/g2.ply"
grep -q "2 faces" "$tmp/out" && ok || bad "gen terrain --faces 2: $(cat "$tmp/out")"
expect_error "gen too few" "^aer: --faces: must be in \[12, 100000000\], got 11$" "$aer" gen relief-sphere --faces 11 -o "$tmp/g.ply"
expect_error "gen too many" "^aer: --faces: must be in \[2, 100000000\], got 100000001$" "$aer" gen terrain --faces 100000001 -o "$tmp/g.ply"
"$aer" gen terrain --help | grep -q "2 to 100000000" && ok || bad "gen terrain --help does not state the face range"
"$aer" --version | grep -q "^aer [0-9]*\.[0-9]*\.[0-9]*" && ok || bad "aer --version: $("$aer" --version)"

# Progress (issue 15): nothing on stderr when it is not a terminal; with --progress (anywhere on
# the line) every long step names itself: loading, the bake's stages, writing, ES's precompute.
expect_ok "bake quiet" "$aer" bake "$tmp/t1.ply" -o "$tmp/pq.aer"
[ ! -s "$tmp/err" ] && ok || bad "bake wrote to stderr without a terminal: $(head -c 300 "$tmp/err")"
expect_ok "bake progress" "$aer" bake "$tmp/t1.ply" -o "$tmp/pp.aer" --progress
for stage in "loading $tmp/t1.ply: reading" "loading $tmp/t1.ply: done (100%)" "bake: hierarchy" \
  "bake: shading: normal field 1 of" "bake: done (100%)" "writing $tmp/pp.aer: writing" "writing $tmp/pp.aer: done (100%)"; do
  grep -qF "$stage" "$tmp/err" && ok || bad "bake --progress lacks '$stage': $(head -c 600 "$tmp/err")"
done
cmp -s "$tmp/pq.aer" "$tmp/pp.aer" && ok || bad "--progress changed the bake's bytes"
[ "$(grep -c '' "$tmp/err")" -lt 60 ] && ok || bad "--progress wrote $(grep -c '' "$tmp/err") lines for a 20k bake"
expect_ok "render progress" "$aer" --progress render "$tmp/t1.ply" -o "$tmp/pr.png" --size 32x32 --method exaggerated
for stage in "bake: shading" "exaggerated shading precompute: smoothing normals" "exaggerated shading precompute: done (100%)"; do
  grep -qF "$stage" "$tmp/err" && ok || bad "render --progress lacks '$stage': $(head -c 600 "$tmp/err")"
done
expect_ok "render quiet" "$aer" render "$tmp/t1.ply" -o "$tmp/pr.png" --size 32x32 --method exaggerated
[ ! -s "$tmp/err" ] && ok || bad "render wrote to stderr without a terminal: $(head -c 300 "$tmp/err")"

# export: one frame of aer baked into PLY colours. A mesh and its .aer give the same bytes, a saved
# camera the same as the orbit it came from; vertex colours sit on the vertices; the file loads.
expect_ok "export aer" "$aer" export "$tmp/t1.aer" -o "$tmp/e1.ply" --distance 2 --size 256x256
grep -q "face colours; blend level1" "$tmp/out" && ok || bad "export: $(cat "$tmp/out")"
expect_ok "export mesh" "$aer" export "$tmp/t1.ply" -o "$tmp/e2.ply" --distance 2 --size 256x256
cmp -s "$tmp/e1.ply" "$tmp/e2.ply" && ok || bad "export of a mesh and of its .aer differ"
head -c 400 "$tmp/e1.ply" | grep -qa "property uchar red" && ok || bad "export PLY has no colours"
expect_ok "export camera" "$aer" export "$tmp/t1.aer" -o "$tmp/e3.ply" --camera "$tmp/distance 2.json" --size 256x256
cmp -s "$tmp/e1.ply" "$tmp/e3.ply" && ok || bad "export --camera differs from the orbit it was saved from"
expect_ok "export far" "$aer" export "$tmp/t1.aer" -o "$tmp/e4.ply" --distance 6 --size 256x256 --view-floor 0.5
cmp -s "$tmp/e1.ply" "$tmp/e4.ply" && bad "export at another distance and floor wrote the same colours" || ok
expect_ok "export vertex json" "$aer" export "$tmp/t1.aer" -o "$tmp/ev.ply" --colours vertex --json
grep -q '"blend"' "$tmp/out" && grep -q '"colours": "vertex"' "$tmp/out" && ok || bad "export --json: $(head -c 300 "$tmp/out")"
[ "$(head -c 300 "$tmp/ev.ply" | grep -a -A1 '^property float z$' | tail -1)" = "property uchar red" ] && ok ||
  bad "export --colours vertex: no vertex colours"
expect_ok "export reload" "$aer" info "$tmp/ev.ply"
expect_error "export bad colours" "not face or vertex" "$aer" export "$tmp/t1.aer" -o "$tmp/x.ply" --colours edge
expect_error "export missing camera" "nothere.json" "$aer" export "$tmp/t1.aer" -o "$tmp/x.ply" --camera "$tmp/nothere.json"
expect_error "export unwritable" "nodir" "$aer" export "$tmp/t1.aer" -o "$tmp/nodir/x.ply"
expect_error "export camera and distance" "excludes" "$aer" export "$tmp/t1.aer" -o "$tmp/x.ply" --camera "$tmp/distance 2.json" --distance 3
[ ! -e "$tmp/x.ply" ] && ok || bad "a failed export left $tmp/x.ply"

# export for the web (issue 16): .glb and .html, the same bytes from a mesh and its .aer and on
# every run, the options that only a PLY takes refused, the paper style refused, nothing half-written.
expect_ok "export glb" "$aer" export "$tmp/t1.aer" -o "$tmp/w1.glb"
grep -q "glTF binary, meshopt-compressed" "$tmp/out" && ok || bad "export glb: $(cat "$tmp/out")"
[ "$(head -c 4 "$tmp/w1.glb")" = "glTF" ] && ok || bad "export .glb does not start with glTF"
expect_ok "export glb from mesh" "$aer" export "$tmp/t1.ply" -o "$tmp/w2.glb"
cmp -s "$tmp/w1.glb" "$tmp/w2.glb" && ok || bad "export .glb of a mesh and of its .aer differ"
expect_ok "export glb plain" "$aer" export "$tmp/t1.aer" -o "$tmp/w3.glb" --no-compress --json
grep -q '"compressed": false' "$tmp/out" && ok || bad "export --no-compress --json: $(head -c 300 "$tmp/out")"
expect_ok "export glb reload" "$aer" info "$tmp/w1.glb"
grep -q "faces *$faces" "$tmp/out" && ok || bad "the compressed .glb reads back another face count: $(head -5 "$tmp/out")"
expect_ok "export glb plain reload" "$aer" info "$tmp/w3.glb"
grep -q "faces *$faces" "$tmp/out" && ok || bad "assimp reads another face count from the plain .glb: $(head -5 "$tmp/out")"
expect_ok "export html" "$aer" export "$tmp/t1.aer" -o "$tmp/w1.html" --azimuth 60
expect_ok "export html again" "$aer" export "$tmp/t1.aer" -o "$tmp/w2.html" --azimuth 60
cmp -s "$tmp/w1.html" "$tmp/w2.html" && ok || bad "export .html is not deterministic"
grep -q '<script id="aer-model" type="application/octet-stream">Z2xURg' "$tmp/w1.html" && ok ||
  bad "export .html does not hold the model"
expect_error "export glb colours" "--colours applies to a PLY output" "$aer" export "$tmp/t1.aer" -o "$tmp/x.glb" --colours vertex
expect_error "export glb size" "--size applies to a PLY output" "$aer" export "$tmp/t1.aer" -o "$tmp/x.glb" --size 64x64
expect_error "export ply no-compress" "--no-compress applies to a .glb or .html output" "$aer" export "$tmp/t1.aer" -o "$tmp/x.ply" --no-compress
expect_error "export glb paper" "x.glb: the web export carries the adaptive style.*--style adaptive" "$aer" export "$tmp/t1.ply" -o "$tmp/x.glb" --style paper
expect_error "export html unwritable" "nodir" "$aer" export "$tmp/t1.aer" -o "$tmp/nodir/x.html"
[ ! -e "$tmp/x.glb" ] && [ ! -e "$tmp/x.ply" ] && ok || bad "a failed web export left a file"


# eval (issue 9): per-class contrast, enhancement over Lambert, noise, silhouettes; JSON keys.
expect_ok "eval" "$aer" eval "$tmp/t1.aer" --methods lambert,aer --size 128x128 --distances 2,4
grep -qE '^    enhancement aer +[0-9.]+ +[0-9.]+$' "$tmp/out" && ok || bad "eval table lacks enhancement rows: $(cat "$tmp/out")"
expect_ok "eval json" "$aer" eval "$tmp/t1.ply" --methods aer --size 128x128 --distances 2,4 --json
for key in contrast enhancement rms_ratio noise noise_energy mean_brightness silhouette_mismatch scale blend; do
  grep -q "^  \"$key\": " "$tmp/out" && ok || bad "eval --json lacks $key"
done
json_block enhancement | grep -qE '^    "small": \{' && ok || bad "eval --json lacks enhancement.small"
json_block silhouette_mismatch | tr -d ' \n' | grep -qE '"aer":\[0,0\]' && ok || bad "eval: aer's silhouette differs from the ID pass: $(json_block silhouette_mismatch)"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n' >"$tmp/tet.obj"
expect_error "eval untagged mesh" "tet.obj: no per-face feature tags" "$aer" eval "$tmp/tet.obj" --size 32x32 --distances 3
expect_error "eval unknown method" "phong" "$aer" eval "$tmp/t1.aer" --methods lambert,phong
expect_error "eval bad size" "--size" "$aer" eval "$tmp/t1.aer" --size 4x4

ls "$tmp" | grep -q '\.tmp' && bad "temporary files left in $tmp" || ok

echo "cli: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
