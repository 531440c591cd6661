// aer as a library: load a mesh, bake it, render one PNG headlessly (EGL), from the installed
// package (examples/CMakeLists.txt: find_package(aer) and aer::gl).
//   snapshot MESH OUT.png [DISTANCE]
#include <cstdio>
#include <string>

#include "aer/bake.hpp"
#include "aer/camera.hpp"
#include "aer/error.hpp"
#include "aer/image.hpp"
#include "aer/io.hpp"
#include "aer/render.hpp"
#include "aer/version.hpp"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: snapshot MESH OUT.png [DISTANCE]\n");
    return 2;
  }
  try {
    const aer::Bake bake = aer::bakeMesh(aer::loadMesh(argv[1]), aer::BakeParams{});
    aer::RenderParams params;
    params.width = 640;
    params.height = 480;
    aer::OrbitParams orbit;
    orbit.distance =
        argc > 3 ? std::stof(argv[3]) : aer::framingDistance(orbit.fov_deg, 640.0f / 480.0f);
    const aer::Camera camera = aer::makeCamera(aer::orbitPose(bake.sphere, orbit), bake.sphere);
    auto context = aer::createHeadlessContext();
    aer::Renderer renderer(*context);
    renderer.upload(bake);
    renderer.draw(camera, params);
    aer::writePng(argv[2], renderer.readImage());
    std::printf("%s: %u faces, %u levels, %s\n", argv[2], bake.mesh.faceCount(), bake.levelCount(),
                aer::versionText("aer").c_str());
    return 0;
  } catch (const aer::Error& e) {
    std::fprintf(stderr, "snapshot: %s\n", e.what());
    return 1;
  }
}
