#!/usr/bin/env bash
# Runs the libFuzzer targets for a bounded time, both at once (one core each):
#   fuzz/run.sh FUZZ_BUILD_DIR AER_BINARY [SECONDS]   (default 60 s each)
# aer_fuzz_mesh starts from tests/data/bad and .glb files that AER_BINARY (any aer build) exports
# from it; aer_fuzz_aer from .aer files that it bakes from that corpus. New inputs go to a temporary directory, crashes to
# FUZZ_BUILD_DIR/fuzz-artifacts/ (reproduce with: FUZZ_BUILD_DIR/fuzz/aer_fuzz_<name> FILE).
# Leaks are checked (no GL here), except assimp's on its error paths (fuzz/lsan-suppressions.txt).
set -euo pipefail
build=$1
aer=$2
seconds=${3:-60}
src=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
artifacts=$build/fuzz-artifacts
mkdir -p "$artifacts" "$work/aer-seeds" "$work/aer-new" "$work/mesh-new" "$work/mesh-seeds"
cp "$src"/tests/data/bad/* "$work/mesh-seeds/"

for mesh in one_triangle.ply one_triangle.off mixed_polygons.ply nonmanifold_fan.obj \
            duplicate_faces.obj index_negative_relative.obj; do
  # Both styles: the file formats differ (version 3 per face, 5 per vertex).
  "$aer" bake "$src/tests/data/bad/$mesh" -o "$work/aer-seeds/${mesh%.*}.aer" >/dev/null
  "$aer" bake "$src/tests/data/bad/$mesh" -o "$work/aer-seeds/${mesh%.*}-paper.aer" --style paper >/dev/null
done
# SPEC §11: embedded textures (PNG through stb_image), colours and texture coordinates.
for model in "$src"/tests/data/appearance/*.glb; do
  name=$(basename "$model" .glb)
  cp "$model" "$work/mesh-seeds/$name.glb"
  "$aer" export "$model" -o "$work/mesh-seeds/$name-aer.glb" >/dev/null
  "$aer" bake "$model" -o "$work/aer-seeds/$name.aer" >/dev/null
done
for mesh in one_triangle.ply mixed_polygons.ply nonmanifold_fan.obj; do
  "$aer" export "$src/tests/data/bad/$mesh" -o "$work/mesh-seeds/${mesh%.*}.glb" >/dev/null
  "$aer" export "$src/tests/data/bad/$mesh" -o "$work/mesh-seeds/${mesh%.*}-plain.glb" --no-compress >/dev/null
done

export OMP_NUM_THREADS=1
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$src/fuzz/lsan-suppressions.txt:print_suppressions=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1}
fuzz() {  # fuzz NAME NEW_DIR SEED_DIR: one target, its log in $work/NAME.log
  "$build/fuzz/aer_fuzz_$1" -max_total_time="$seconds" -timeout=30 -rss_limit_mb=2048 \
    -max_len=16384 -print_final_stats=1 -artifact_prefix="$artifacts/$1-" "$2" "$3" \
    >"$work/$1.log" 2>&1
}
fuzz aer "$work/aer-new" "$work/aer-seeds" &
aer_pid=$!
fuzz mesh "$work/mesh-new" "$work/mesh-seeds" &
mesh_pid=$!
status=0
for name in aer mesh; do
  pid_var=${name}_pid
  if wait "${!pid_var}"; then
    runs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$work/$name.log" | grep -o '[0-9]*$')
    echo "fuzz: aer_fuzz_$name ${seconds} s, ${runs:-?} inputs, no failure"
  else
    status=1
    echo "fuzz: aer_fuzz_$name FAILED; the end of its log:"
    tail -60 "$work/$name.log"
    ls "$artifacts" | sed "s|^|  artifact: $artifacts/|"
  fi
done
exit $status
