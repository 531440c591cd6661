#!/usr/bin/env bash
# Regenerates docs/figures/: the `aer compare` grids of both generated models (the paper's Figs. 8
# and 9: methods x distances) and the `aer eval` tables that docs/evaluation.md quotes, with the
# SPEC defaults and with the options beyond the paper. Deterministic for a given renderer.
#
#   scripts/make-figures.sh [path/to/aer]      default: build/aer (make build)
#
# Takes about a minute on a CPU machine (llvmpipe); most of it is Exaggerated Shading's
# precompute, done once per model and command.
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

distances=1.5,2.5,4,6.5
methods=lambert,aer,exaggerated,radiance-scaling

for model in terrain relief-sphere; do
  "$aer" gen "$model" -o "$model.ply" > /dev/null
  "$aer" bake "$model.ply" -o "$model.aer" > /dev/null
  # Fig. 8/9 grid: 4 methods x 4 distances, cells 256 x 256 (about 0.4 MB per PNG).
  "$aer" compare "$model.aer" -o "$out/$model-compare.png" --methods "$methods" \
    --distances "$distances" --size 256x256 > /dev/null
  # The tables: SPEC defaults, every method.
  "$aer" eval "$model.aer" --distances "$distances" > "$out/$model-eval.txt"
  "$aer" eval "$model.aer" --distances "$distances" --json > "$out/$model-eval.json"
  # Each baked level alone, and aer under the options beyond the paper (SPEC §5) and under the
  # key light that is "up" only for y-up models (SPEC §3.1 says why the default is not that).
  {
    echo "# aer with each baked level alone (flat per face, as drawn)"
    "$aer" eval "$model.aer" --distances "$distances" --methods aer --levels-alone
    echo
    echo "# --weight log"
    "$aer" eval "$model.aer" --distances "$distances" --methods aer --weight log
    echo
    echo "# --view-floor 0.25"
    "$aer" eval "$model.aer" --distances "$distances" --methods aer --view-floor 0.25
    echo
    echo "# --weight log --view-floor 0.25"
    "$aer" eval "$model.aer" --distances "$distances" --methods aer --weight log --view-floor 0.25
    echo
    echo "# baked with --key-light -1,2,1 (SPEC §3.1's former default: up-left-front for y-up models)"
    "$aer" bake "$model.ply" -o "$model-yup.aer" --key-light=-1,2,1 > /dev/null
    "$aer" eval "$model-yup.aer" --distances "$distances" --methods aer
    for rule in off local; do
      echo
      echo "# baked with --smooth-rule $rule (SPEC §4: off = own patch light, local = own and adjacent patches)"
      "$aer" bake "$model.ply" -o "$model-$rule.aer" --smooth-rule "$rule" > /dev/null
      "$aer" eval "$model-$rule.aer" --distances "$distances" --methods aer
    done
    if [[ $model == relief-sphere ]]; then
      # The mid-scale curve seen more head-on (the groove is at the equator): docs/evaluation.md,
      # "Why the others do not hold", point 3.
      for elevation in 0 10 20; do
        echo
        echo "# --elevation $elevation, each level alone"
        "$aer" eval "$model.aer" --distances "$distances" --methods aer --levels-alone --elevation "$elevation"
      done
    fi
  } > "$out/$model-eval-options.txt"
done

ls -l "$out"
