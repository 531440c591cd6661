#!/usr/bin/env bash
# The main job on a generated default model: generate the terrain, describe it, bake it, and render
# it near, mid and far (aer render --distances, in bounding-sphere radii), compare the methods,
# export aer's shading as PLY colours and the bake as a web page, and map a real DEM, into out/.
set -euo pipefail
build=${1:-build}
aer="$build/aer"
mkdir -p out
"$aer" gen terrain -o out/terrain.ply
"$aer" info out/terrain.ply
"$aer" bake out/terrain.ply -o out/terrain.aer
"$aer" info out/terrain.aer
# Writes out/terrain-d1.5.png (near), out/terrain-d2.5.png (mid), out/terrain-d5.png (far).
"$aer" render out/terrain.aer -o out/terrain.png --distances 1.5,2.5,5 --size 1024x1024
# The paper's Figs. 8 and 9: lambert, aer, exaggerated, radiance-scaling x near, mid, far.
"$aer" compare out/terrain.aer -o out/terrain-compare.png --distances 1.5,2.5,5
# aer's mid view in the colours of a PLY, for MeshLab, Blender and the like.
"$aer" export out/terrain.aer -o out/terrain-shaded.ply --distance 2.5
# The bake in one self-contained page: open out/terrain.html in a browser (WebGL2), offline.
"$aer" export out/terrain.aer -o out/terrain.html
# A real DEM (tests/data/dem/: 1 m airborne lidar of Slovenia) as terrain users see it: aer's relief
# map on the DEM's own grid, a GeoTIFF that QGIS lays over the DEM, beside the multidirectional
# hillshade on the same grid.
dem=tests/data/dem/lidar-slovenia-1m.tif
"$aer" info "$dem"
"$aer" map "$dem" -o out/lidar-slovenia-1m-map.tif
"$aer" map "$dem" --method hillshade-multi -o out/lidar-slovenia-1m-hillshade.tif
echo "demo: outputs"
for f in out/terrain-d1.5.png out/terrain-d2.5.png out/terrain-d5.png out/terrain-compare.png \
         out/terrain-shaded.ply out/terrain.html out/lidar-slovenia-1m-map.tif \
         out/lidar-slovenia-1m-hillshade.tif; do
  [ -s "$f" ] || { echo "demo: $f was not written" >&2; exit 1; }
  echo "  $f"
done
