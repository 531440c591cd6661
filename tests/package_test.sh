#!/usr/bin/env bash
# The installed package (issue 17): `cmake --install` into a temporary prefix, then examples/ built
# against it twice — through find_package(aer) (CMake) and through pkg-config — and run. Both
# programs must write the same non-blank PNG, aer --version must name the project version, and no
# installed header may include one from the source tree.
# Usage: package_test.sh BUILD_DIR SOURCE_DIR
set -uo pipefail
build=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
bad() { echo "FAIL: $*"; fails=$((fails + 1)); }

cmake --install "$build" --prefix "$tmp/prefix" >"$tmp/install.log" 2>&1 || { cat "$tmp/install.log"; exit 1; }
for f in include/aer/bake.hpp include/aer/render.hpp include/aer/render_target.hpp include/aer/version.hpp \
         lib/libaer_core.a lib/libaer_gl.a lib/cmake/aer/aerConfig.cmake lib/pkgconfig/aer.pc bin/aer; do
  [ -e "$tmp/prefix/$f" ] || bad "not installed: $f"
done
if grep -rn '#include "\.\./\|#include "src/\|#include "[a-z_]*\.hpp"' "$tmp/prefix/include/aer" >"$tmp/private"; then
  bad "installed headers include private ones: $(cat "$tmp/private")"
fi
version=$(sed -n 's/^project(aer VERSION \([0-9.]*\).*/\1/p' "$src/CMakeLists.txt")
"$tmp/prefix/bin/aer" --version | grep -q "^aer $version" || bad "aer --version does not say $version: $("$tmp/prefix/bin/aer" --version)"

"$tmp/prefix/bin/aer" gen relief-sphere --faces 4000 -o "$tmp/r.ply" >/dev/null || bad "aer gen failed"
# CMake consumer (the source tree is not on any path it is given).
if cmake -S "$src/examples" -B "$tmp/cmake-build" -DCMAKE_PREFIX_PATH="$tmp/prefix" >"$tmp/cfg.log" 2>&1 &&
   cmake --build "$tmp/cmake-build" >"$tmp/build.log" 2>&1; then
  "$tmp/cmake-build/snapshot" "$tmp/r.ply" "$tmp/cmake.png" >"$tmp/run.log" 2>&1 || bad "snapshot (CMake): $(cat "$tmp/run.log")"
else
  bad "examples/ did not build against the installed package: $(tail -20 "$tmp/cfg.log" "$tmp/build.log")"
fi
# A consumer that includes every installed public header, sets no C++ standard (GCC 12 defaults
# to C++17) and links both targets: the exported targets must carry what the headers need.
mkdir -p "$tmp/all-headers"
{
  for h in "$tmp"/prefix/include/aer/*.hpp; do echo "#include <aer/$(basename "$h")>"; done
  echo 'int main() { aer::Mesh mesh; return int(mesh.vertexCount()); }'
} >"$tmp/all-headers/main.cpp"
cat >"$tmp/all-headers/CMakeLists.txt" <<'CMAKE'
cmake_minimum_required(VERSION 3.25)
project(all_headers LANGUAGES CXX)
find_package(aer REQUIRED)
add_executable(all_headers main.cpp)
target_link_libraries(all_headers PRIVATE aer::core aer::gl)
CMAKE
if ! { cmake -S "$tmp/all-headers" -B "$tmp/all-build" -DCMAKE_PREFIX_PATH="$tmp/prefix" >"$tmp/all.log" 2>&1 &&
       cmake --build "$tmp/all-build" >>"$tmp/all.log" 2>&1 && "$tmp/all-build/all_headers"; }; then
  bad "a consumer of every public header with no C++ standard of its own did not build: $(grep -m5 -i 'error' "$tmp/all.log")"
fi
# pkg-config consumer.
export PKG_CONFIG_PATH="$tmp/prefix/lib/pkgconfig"
if flags=$(pkg-config --static --cflags --libs aer) &&
   ${CXX:-c++} -O1 "$src/examples/snapshot.cpp" $flags -o "$tmp/snapshot-pc" >"$tmp/pc.log" 2>&1; then
  "$tmp/snapshot-pc" "$tmp/r.ply" "$tmp/pc.png" >"$tmp/run.log" 2>&1 || bad "snapshot (pkg-config): $(cat "$tmp/run.log")"
else
  bad "examples/snapshot.cpp did not build with pkg-config: $(tail -20 "$tmp/pc.log")"
fi
if [ -s "$tmp/cmake.png" ] && [ -s "$tmp/pc.png" ]; then
  cmp -s "$tmp/cmake.png" "$tmp/pc.png" || bad "the two consumers wrote different images"
  # Not blank: a 640x480 PNG of the background alone compresses to about 1 KB; a shaded sphere
  # filling the view takes tens.
  [ "$(wc -c <"$tmp/cmake.png")" -gt 10000 ] || bad "snapshot wrote a near-empty PNG ($(wc -c <"$tmp/cmake.png") bytes)"
fi
# The Python module, where the build has one: installed beside the libraries, importable from there.
if [ -d "$build/python" ]; then
  module=$(find "$tmp/prefix/lib" -name 'aer.cpython-*.so' | head -1)
  if [ -z "$module" ]; then
    bad "the Python module was not installed"
  else
    PYTHONPATH=$(dirname "$module") /usr/bin/python3 -c "import aer; assert aer.__version__ == '$version'" ||
      bad "the installed Python module does not import from $(dirname "$module")"
  fi
fi
[ $fails -eq 0 ] && echo "package: installed, built by CMake and pkg-config, ran" || echo "package: $fails failed"
exit $((fails > 0))
