#!/usr/bin/env bash
# Writes the bad-input corpus (tests/data/bad by default, or the directory given): small mesh
# files that are empty, truncated, lying about their counts, out of range, non-finite, huge,
# degenerate or odd in topology, plus random bytes under several extensions. The files are
# committed; tests/bad_input_test.sh regenerates them into a temporary directory and compares, so
# this script and the corpus cannot drift apart. The fuzzers (fuzz/) start from the same files.
#
# Only bash builtins write bytes (printf with \x escapes), so the output is the same everywhere.
# Expected outcomes of every file are in the table at the top of tests/bad_input_test.sh.
set -euo pipefail
out=${1:-"$(cd "$(dirname "$0")/.." && pwd)/tests/data/bad"}
mkdir -p "$out"
cd "$out"
rm -f ./*.ply ./*.obj ./*.off ./*.stl ./*.bin

# Little-endian bytes of float 0 and 1 and of int32 0, 1, 2.
f0='\x00\x00\x00\x00' f1='\x00\x00\x80\x3f'
i0='\x00\x00\x00\x00' i1='\x01\x00\x00\x00' i2='\x02\x00\x00\x00'

binary_header() {  # binary_header VERTICES FACES
  printf 'ply\nformat binary_little_endian 1.0\nelement vertex %s\n' "$1"
  printf 'property float x\nproperty float y\nproperty float z\n'
  printf 'element face %s\nproperty list uchar int vertex_indices\nend_header\n' "$2"
}
ascii_header() {  # ascii_header VERTICES FACES
  printf 'ply\nformat ascii 1.0\nelement vertex %s\n' "$1"
  printf 'property float x\nproperty float y\nproperty float z\n'
  printf 'element face %s\nproperty list uchar int vertex_indices\nend_header\n' "$2"
}

# --- empty, truncated, lying headers ---------------------------------------------------------
: >empty.ply
: >empty.obj
binary_header 3 1 >header_only.ply
# Two and a half vertices of three, no face.
{ binary_header 3 1; printf "$f0$f0$f0$f1$f0$f0$f0$f1"; } >truncated_binary.ply
# All vertices, the face cut inside its index list.
{ binary_header 3 1; printf "$f0$f0$f0$f1$f0$f0$f0$f1$f0"; printf "\x03$i0$i1"; } \
  >truncated_face.ply
# 2^31 faces claimed, one triangle's worth of data: must be refused before any allocation.
{ binary_header 3 2147483648; printf "$f0$f0$f0$f1$f0$f0$f0$f1$f0"; printf "\x03$i0$i1$i2"; } \
  >huge_face_count.ply
# 2^32 - 1 vertices claimed.
{ binary_header 4294967295 1; printf "$f0$f0$f0"; } >huge_vertex_count.ply
# A list of 255 corners in a face that holds three.
{ binary_header 3 1; printf "$f0$f0$f0$f1$f0$f0$f0$f1$f0"; printf "\xff$i0$i1$i2"; } \
  >long_face_list.ply
printf 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n' >no_end_header.ply
printf 'solid cut\n  facet normal 0 0 1\n    outer loop\n      vertex 0 0 0\n' >truncated.stl
# Binary STL: 80-byte header, a count of 1000 triangles, bytes for one.
{ printf '%080d' 0; printf '\xe8\x03\x00\x00'; printf "$f0$f0$f1$f0$f0$f0$f1$f0$f0$f0$f1$f0"
  printf '\x00\x00'; } >truncated_binary.stl

# --- indices ---------------------------------------------------------------------------------
v3='v 0 0 0\nv 1 0 0\nv 0 1 0\n'
printf "${v3}f 0 1 2\n" >index_zero.obj
printf "${v3}f -3 -2 -1\n" >index_negative_relative.obj  # OBJ: relative to the last vertex, valid
printf "${v3}f -1 -2 -7\n" >index_negative_out_of_range.obj
printf "${v3}f 1 2 4000000000\n" >index_far.obj
printf "${v3}f 1 2 4\n" >index_one_past.obj
{ ascii_header 3 1; printf '0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n'; } >index_negative.ply
{ binary_header 3 1; printf "$f0$f0$f0$f1$f0$f0$f0$f1$f0"; printf "\x03$i0$i1\xff\xff\xff\x7f"; } \
  >index_far.ply
printf 'OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n' >index_out_of_range.off
# glTF: two triangles, the second naming vertex 5 of 3 (assimp 5.2 drops such a triangle without a word).
printf '%s\n' '{"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],' \
  '"meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],' \
  '"buffers":[{"byteLength":48,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAABAAIAAAABAAUA"}],' \
  '"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":12}],' \
  '"accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},' \
  '{"bufferView":1,"componentType":5123,"count":6,"type":"SCALAR"}]}' >index_out_of_range.gltf

# --- coordinates -----------------------------------------------------------------------------
printf 'v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n' >nan.obj
printf 'v 0 0 inf\nv 1 0 0\nv 0 1 0\nf 1 2 3\n' >inf.obj
{ ascii_header 3 1; printf '0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n'; } >nan.ply
{ ascii_header 3 1; printf '0 0 0\n1 0 -inf\n0 1 0\n3 0 1 2\n'; } >inf.ply
# NaN bits in a binary PLY.
{ binary_header 3 1; printf "$f0$f0\x00\x00\xc0\x7f$f1$f0$f0$f0$f1$f0"; printf "\x03$i0$i1$i2"; } \
  >nan_binary.ply
# 1e39 overflows float: read as infinite.
printf 'v 0 0 0\nv 1e39 0 0\nv 0 1 0\nf 1 2 3\n' >float_overflow.obj
# 1e30: finite floats, but squared lengths and cross products overflow.
printf 'v 0 0 0\nv 1e30 0 0\nv 0 1e30 0\nv 1e30 1e30 1e30\nf 1 2 3\nf 2 4 3\n' >coords_1e30.obj
# 1e-30: finite and tiny; areas underflow to zero.
printf 'v 0 0 0\nv 1e-30 0 0\nv 0 1e-30 0\nv 1e-30 1e-30 1e-30\nf 1 2 3\nf 2 4 3\n' \
  >coords_1e-30.obj

# --- degenerate and odd topology -------------------------------------------------------------
# Every face has zero area: collinear corners, and repeated corners.
printf 'v 0 0 0\nv 1 0 0\nv 2 0 0\nv 3 0 0\nf 1 2 3\nf 2 3 4\nf 1 3 4\n' >all_degenerate.obj
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 1 2\nf 2 3 3\nf 1 1 1\n' >repeated_corners.obj
# All vertices at one point (they weld into one): zero extent, zero bounding radius.
printf 'v 1 1 1\nv 1 1 1\nv 1 1 1\nf 1 2 3\nf 3 2 1\n' >single_point.obj
printf "${v3}f 1 2 3\n" >one_triangle.obj
{ binary_header 3 1; printf "$f0$f0$f0$f1$f0$f0$f0$f1$f0"; printf "\x03$i0$i1$i2"; } \
  >one_triangle.ply
printf 'OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n' >one_triangle.off
# The same triangle three times, once reversed.
printf "${v3}f 1 2 3\nf 1 2 3\nf 3 2 1\n" >duplicate_faces.obj
# Non-manifold: five triangles on the edge (0,1), a bow tie sharing only vertex 0.
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nv 0 0 -1\nv 0.5 0.5 0.5\n' >nonmanifold_fan.obj
printf 'f 1 2 3\nf 1 2 4\nf 1 2 5\nf 1 2 6\nf 1 2 7\n' >>nonmanifold_fan.obj
printf 'v -1 0 0\nv -1 1 0\nv -1 -1 0\nv -1 0 1\nf 1 8 9\nf 1 10 11\n' >>nonmanifold_fan.obj
# A triangle, a quad and a pentagon (fan-triangulated: 1 + 2 + 3 triangles).
{ ascii_header 9 3
  printf '0 0 0\n1 0 0\n0 1 0\n2 0 0\n3 0 0\n3 1 0\n2 1 0\n4 0 0\n5 0 0\n'
  printf '3 0 1 2\n4 3 4 5 6\n5 7 8 5 4 6\n'; } >mixed_polygons.ply
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nv 3 0 0\nv 3 1 0\nv 2 1 0\nv 4 0 0\nv 5 0 0\n' \
  >mixed_polygons.obj
printf 'f 1 2 3\nf 4 5 6 7\nf 8 9 6 5 7\n' >>mixed_polygons.obj
# Points and lines only: no surface.
printf "${v3}p 1\nl 1 2\n" >points_lines.obj
# A big-endian binary triangle: valid.
{ printf 'ply\nformat binary_big_endian 1.0\nelement vertex 3\n'
  printf 'property float x\nproperty float y\nproperty float z\n'
  printf 'element face 1\nproperty list uchar int vertex_indices\nend_header\n'
  printf '\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x3f\x80\x00\x00\x00\x00\x00\x00'
  printf '\x00\x00\x00\x00\x00\x00\x00\x00\x3f\x80\x00\x00\x00\x00\x00\x00'
  printf '\x03\x00\x00\x00\x00\x00\x00\x00\x01\x00\x00\x00\x02'; } >one_triangle_be.ply
# An unused NaN vertex: SPEC §1 makes every non-finite coordinate an error.
# (assimp's OBJ reader drops unreferenced vertices before aer sees them; PLY keeps them.)
printf "${v3}v nan 0 0\nf 1 2 3\n" >unused_nan_vertex.obj
{ ascii_header 4 1; printf '0 0 0\n1 0 0\n0 1 0\nnan 0 0\n3 0 1 2\n'; } >unused_nan_vertex.ply
# A valid triangle beside an unused vertex far away (unreferenced vertices are dropped on load).
printf "v 0 0 0\nv 0.5 0 0\nv 0 0.5 0\nv 1e30 1e30 1e30\nf 1 2 3\n" >unused_far_vertex.obj

# --- random bytes (fixed seed, a 32-bit LCG in shell arithmetic) -----------------------------
random_bytes() {  # random_bytes SEED COUNT
  local state=$1 n=$2 i byte chunk=''
  for ((i = 0; i < n; ++i)); do
    state=$(((state * 1103515245 + 12345) & 0xffffffff))
    printf -v byte '\\x%02x' $(((state >> 16) & 0xff))
    chunk+=$byte
  done
  printf "$chunk"
}
random_bytes 1 4096 >random.bin
random_bytes 2 4096 >random.ply
random_bytes 3 4096 >random.obj
random_bytes 4 4096 >random.off
random_bytes 5 4096 >random.stl
# A valid PLY header over random body bytes.
{ binary_header 64 64; random_bytes 6 2048; } >random_body.ply
echo "make-bad-corpus: wrote $(ls | wc -l) files to $out"
