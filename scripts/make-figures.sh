#!/usr/bin/env bash
# Regenerates docs/figures/: the `aer compare` grids of both generated models in both styles (the
# paper's Figs. 8 and 9: methods x distances) and the `aer eval` tables that docs/evaluation.md
# quotes: the defaults of both styles over the sweep of SPEC §8.5, each level alone, and the paper
# style under the options beyond the paper. Deterministic for a given renderer.
#
#   scripts/make-figures.sh [path/to/aer]      default: build/aer (make build)
#
# Takes a few minutes on a CPU machine (llvmpipe, 4x supersampling); much of it is Exaggerated
# Shading's precompute, done once per model and command.
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
aer=${1:-$root/build/aer}
[[ -x $aer ]] || { echo "make-figures: $aer is not an executable (make build first, or pass the aer binary)" >&2; exit 1; }
aer=$(cd "$(dirname "$aer")" && pwd)/$(basename "$aer")
out=$root/docs/figures
mkdir -p "$out"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"  # relative names, so the tables do not carry the temporary path

sweep=1.2,2,3.5,6,9,12        # aer eval's default sweep (SPEC §8.5)
grid=1.2,2,3.5,6,12
paper_distances=1.5,2.5,4,6.5  # the paper style's analysis (docs/evaluation.md, "The paper style")
methods=lambert,aer,exaggerated,radiance-scaling

for model in terrain relief-sphere; do
  "$aer" gen "$model" -o "$model.ply" > /dev/null
  "$aer" bake "$model.ply" -o "$model.aer" > /dev/null
  "$aer" bake "$model.ply" -o "$model-paper.aer" --style paper > /dev/null
  for style in adaptive paper; do
    file=$model.aer suffix=
    [[ $style == paper ]] && file=$model-paper.aer suffix=-paper
    # Fig. 8/9 grid: 4 methods x 5 distances, cells 256 x 256, 2x supersampled.
    "$aer" compare "$file" -o "$out/$model$suffix-compare.png" --methods "$methods" \
      --distances "$grid" --size 256x256 --ssaa 2 > /dev/null
    # The tables: the style's defaults, every method, 512 x 512 with 4x supersampling.
    "$aer" eval "$file" > "$out/$model$suffix-eval.txt"
    "$aer" eval "$file" --json > "$out/$model$suffix-eval.json"
  done
  # Both styles side by side (the README's picture is the terrain's).
  "$aer" compare "$model.ply" -o "$out/$model-styles.png" --methods lambert,aer,radiance-scaling \
    --styles adaptive,paper --distances 1.5,3.5,9 --size 256x256 --ssaa 2 > /dev/null
  "$aer" eval "$model.aer" --methods lambert,aer --levels-alone --json > "$out/$model-levels.json"
  "$aer" eval "$model-paper.aer" --methods lambert,aer --levels-alone --json > "$out/$model-paper-levels.json"
  {
    echo "# adaptive style: each baked level alone"
    "$aer" eval "$model.aer" --methods aer --levels-alone
    echo
    echo "# paper style: each baked level alone"
    "$aer" eval "$model-paper.aer" --methods aer --levels-alone
  } > "$out/$model-levels.txt"
  # The paper style at the distances and without the supersampling of its first analysis, and
  # under the options beyond the paper (SPEC §5) and the key light that is "up" only for y-up
  # models (SPEC §3.1 says why the default is not that).
  pe() { "$aer" eval "$@" --distances "$paper_distances" --ssaa 1; }
  {
    echo "# paper style, SPEC defaults, every method"
    pe "$model-paper.aer"
    echo
    echo "# paper style: each baked level alone (flat per face, as drawn)"
    pe "$model-paper.aer" --methods aer --levels-alone
    echo
    echo "# --weight log"
    pe "$model-paper.aer" --methods aer --weight log
    echo
    echo "# --view-floor 0.25"
    pe "$model-paper.aer" --methods aer --view-floor 0.25
    echo
    echo "# --weight log --view-floor 0.25"
    pe "$model-paper.aer" --methods aer --weight log --view-floor 0.25
    echo
    echo "# baked with --key-light -1,2,1 (SPEC §3.1's former default: up-left-front for y-up models)"
    "$aer" bake "$model.ply" -o "$model-yup.aer" --style paper --key-light=-1,2,1 > /dev/null
    pe "$model-yup.aer" --methods aer
    for rule in off local; do
      echo
      echo "# baked with --smooth-rule $rule (SPEC §4: off = own patch light, local = own and adjacent patches)"
      "$aer" bake "$model.ply" -o "$model-$rule.aer" --style paper --smooth-rule "$rule" > /dev/null
      pe "$model-$rule.aer" --methods aer
    done
    if [[ $model == relief-sphere ]]; then
      # The mid-scale curve seen more head-on (the groove is at the equator): docs/evaluation.md,
      # "The paper style", point 3.
      for elevation in 0 10 20; do
        echo
        echo "# --elevation $elevation, each level alone"
        pe "$model-paper.aer" --methods aer --levels-alone --elevation "$elevation"
      done
    fi
  } > "$out/$model-paper-eval-options.txt"
done
rm -f "$out/terrain-eval-options.txt" "$out/relief-sphere-eval-options.txt"
# Real DEMs of tests/data/dem/ straight down, one pixel per cell (the map's camera: aer map draws
# the same pixels) and twice as near, aer against gdaldem's multidirectional hillshade and
# Radiance Scaling. The SRTM cells, 19.9 x 30.9 m, are not square: the camera's ortho_width.
dem=$root/tests/data/dem
cam() {  # cam FILE ORTHO_WIDTH ORTHO_HEIGHT
  printf '{"eye": [0, 0, 5000], "target": [0, 0, 0], "up": [0, 1, 0], "fov_deg": 40, "projection": "ortho", "ortho_width": %s, "ortho_height": %s}\n' "$2" "$3" > "$1"
}
cam lidar-1.json 256 256
cam lidar-2.json 128 128
"$aer" compare "$dem/lidar-slovenia-1m.tif" -o "$out/dem-lidar.png" \
  --methods aer,hillshade-multi,radiance-scaling --camera lidar-1.json,lidar-2.json --size 256x256 > /dev/null
cam srtm-1.json 4781.3 4945.9
"$aer" compare "$dem/srtm1-wuerzburg.tif" -o "$out/dem-srtm.png" \
  --methods aer,hillshade-multi,radiance-scaling --camera srtm-1.json --size 240x160 > /dev/null
# The tables of docs/evaluation.md, from the JSON above.
if command -v python3 > /dev/null; then
  for model in terrain relief-sphere; do
    python3 "$root/scripts/eval-tables.py" "$out" "$model" > "$out/$model-table.md"
  done
else
  echo "make-figures: no python3, so no docs/figures/*-table.md (the JSON is there)" >&2
fi

ls -l "$out"
