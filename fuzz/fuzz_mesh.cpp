// libFuzzer target: the mesh loader (loadMeshFromMemory: no file is written) and the bake of
// whatever it accepts.
//
// The extension follows the content: "ply" at the start goes to aer's PLY reader, "OFF" to its
// OFF reader, "glTF" to its glTF binary reader (quantised and meshopt-compressed files), "solid"
// or an 84-byte-plus binary to assimp's STL reader (from memory), anything else to aer's OBJ
// reader. A loaded mesh must pass Mesh::validate, bake without error and
// survive the .aer round trip; meshes beyond kMaxBakeFaces are only validated, so that every
// input stays cheap (issue 15: at least 200 inputs a second). Anything but aer::Error is a
// finding.
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "aer/bake.hpp"
#include "aer/error.hpp"
#include "aer/io.hpp"

namespace {

constexpr uint32_t kMaxBakeFaces = 2000;

const char* extensionFor(std::string_view bytes) {
  auto starts = [&](std::string_view prefix) {
    if (bytes.size() < prefix.size()) return false;
    for (size_t i = 0; i < prefix.size(); ++i)
      if ((bytes[i] | 0x20) != (prefix[i] | 0x20)) return false;
    return true;
  };
  if (starts("ply")) return ".ply";
  if (starts("OFF") || starts("COFF") || starts("NOFF") || starts("STOFF")) return ".off";
  if (starts("glTF")) return ".glb";
  if (starts("solid")) return ".stl";
  if (bytes.size() >= 84 && bytes.find('\0') != std::string_view::npos) return ".stl";
  return ".obj";
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  aer::Mesh mesh;
  try {
    mesh = aer::loadMeshFromMemory(bytes, extensionFor(bytes), "fuzz-input");
  } catch (const aer::Error&) {
    return 0;
  }
  mesh.validate();  // throws, so aborts the run, if the loader let anything invalid through
  if (mesh.faceCount() > kMaxBakeFaces) return 0;
  const aer::Bake bake = aer::bakeMesh(mesh, aer::BakeParams{});
  const std::vector<uint8_t> bytes_out = aer::serializeAer(bake);
  const aer::Bake back = aer::deserializeAer(bytes_out.data(), bytes_out.size(), "round trip");
  if (back.source_hash != bake.source_hash) __builtin_trap();
  return 0;
}
