#!/usr/bin/env bash
# Installs every Debian package aer needs to build, test, render headless and run the viewer.
# Idempotent and non-interactive; uses sudo only when not root.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libassimp-dev libglm-dev libepoxy-dev
  libegl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri libgbm1
  libglfw3-dev libimgui-dev libstb-dev libcli11-dev nlohmann-json3-dev
  libembree-dev libomp-dev
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  clang-14 libclang-rt-14-dev  # the libFuzzer targets of `make test` (fuzz/)
  clang-format-14              # `make test-format`
  xvfb xauth
  python3-dev python3-numpy pybind11-dev python3-pytest  # the Python module (python/) and its tests
  python3-dask python3-distributed  # aer.map_tiles on a Dask cluster, and its LocalCluster test
  libmeshoptimizer-dev  # glTF export (EXT_meshopt_compression)
  zlib1g-dev            # the .aer's packed shading values (format 6)
  libxxhash-dev         # the .aer's checksum (format 7), header-only
  chromium              # the web viewer's tests in a real browser (tests/web)
  libgdal-dev           # DEM rasters read and maps written (SPEC §10; src/io/gdal_api.hpp)
  gdal-bin python3-gdal  # gdaldem as the hillshade's anchor, GeoTIFFs made in the tests
)
# node and npm run the web viewer's own tests and the Khronos glTF validator; a machine that has
# them from elsewhere (e.g. NodeSource, whose nodejs conflicts with Debian's npm) keeps its own.
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  packages+=(nodejs npm)
fi

if [ "$(id -u)" -eq 0 ]; then sudo=(); else sudo=(sudo); fi

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [ "$status" = "install ok installed" ] || missing+=("$p")
done

if [ ${#missing[@]} -gt 0 ]; then
  echo "install-deps: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  "${sudo[@]}" apt-get update -qq
  "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# The viewer compiles Dear ImGui's GLFW and OpenGL3 backends from the sources Debian ships as
# documentation. Images that strip /usr/share/doc lose them: unpack them from the .deb instead.
backends=/usr/share/doc/libimgui-dev/examples/backends
if [ ! -f "$backends/imgui_impl_glfw.cpp" ] || [ ! -f "$backends/imgui_impl_opengl3.cpp" ]; then
  # The headers live in /usr/include/imgui/backends; only the sources sit under /usr/share/doc.
  echo "install-deps: restoring Dear ImGui backends from the libimgui-dev package"
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  (cd "$tmp" && apt-get download libimgui-dev >/dev/null 2>&1) ||
    { "${sudo[@]}" apt-get update -qq && (cd "$tmp" && apt-get download libimgui-dev >/dev/null); }
  dpkg-deb -x "$tmp"/libimgui-dev_*.deb "$tmp/x"
  src="$tmp/x/usr/share/doc/libimgui-dev/examples/backends"
  "${sudo[@]}" mkdir -p "$backends"
  for f in imgui_impl_glfw.cpp imgui_impl_opengl3.cpp; do
    if [ -f "$src/$f" ]; then "${sudo[@]}" cp "$src/$f" "$backends/"
    elif [ -f "$src/$f.gz" ]; then gunzip -c "$src/$f.gz" | "${sudo[@]}" tee "$backends/$f" >/dev/null
    fi
  done
fi
# The npm packages of web/package.json (pinned by web/package-lock.json): the glTF validator and
# meshoptimizer's decoder (the copy embedded in the page is web/vendor's, checked against it).
web="$(cd "$(dirname "$0")/.." && pwd)/web"
if [ ! -f "$web/node_modules/gltf-validator/package.json" ] ||
   [ ! -f "$web/node_modules/meshoptimizer/package.json" ] ||
   [ "$web/package-lock.json" -nt "$web/node_modules/.package-lock.json" ]; then
  echo "install-deps: installing the npm packages of web/package.json"
  (cd "$web" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
fi
echo "install-deps: all packages present"
