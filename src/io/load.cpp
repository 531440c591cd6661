// Mesh input (SPEC §1): every format goes to one indexed triangle list, polygons fan-triangulated,
// identical positions welded (adjacency depends on it: STL gives every face corner its own
// vertex), unreferenced vertices dropped. This file is the registry of the readers (readers.hpp:
// one file per format) and what every reader's triangles go through: the coordinate and index
// checks and the weld.
//   PLY   ply_read.cpp     our own: counts checked against the file, the `feature` tag kept
//   OFF   off_read.cpp     our own (assimp's clamps out-of-range indices silently)
//   OBJ   obj_read.cpp     our own (assimp's is slow on small files, no lines in errors)
//   glTF  gltf_read.cpp    our own for what assimp 5.2 cannot read (meshopt, quantised)
//   else  assimp_read.cpp  every other format assimp reads; scene graph flattened with its
//                          node transforms
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "aer/error.hpp"
#include "aer/io.hpp"
#include "gltf_read.hpp"
#include "readers.hpp"

namespace aer {

using io::fail;
using io::kCheckShare;
using io::kReadShare;
using io::RawMesh;
using io::report;

// Largest coordinate magnitude accepted (see the check in loadMesh).
constexpr float kMaxCoordinate = 1e9f;

namespace {

// The formats aer parses itself, from bytes in memory, in the order they are asked: the first
// that claims a file (by its lower-case extension and its first kMaxPlyHeaderBytes) reads it.
// Every other file goes to assimp (or, for a .glb assimp cannot read, to gltf_read.cpp).
struct Reader {
  const char* name;
  bool (*claims)(const std::string& ext, std::string_view prefix);
  RawMesh (*read)(const std::string& path, std::string_view bytes,
                  const ProgressCallback& progress);
};
constexpr Reader kReaders[] = {
    {"PLY", io::claimsPly, io::readPlyBytes},  // by its magic, whatever the name, as assimp would
    {"OFF", [](const std::string& ext, std::string_view) { return ext == ".off"; },
     io::readOffBytes},
    {"OBJ", [](const std::string& ext, std::string_view) { return ext == ".obj"; },
     io::readObjBytes},
};

const Reader* ownReader(const std::string& ext, std::string_view prefix) {
  for (const Reader& r : kReaders)
    if (r.claims(ext, prefix)) return &r;
  return nullptr;
}

// Every reader's output is checked and welded here.
Mesh finishLoad(const std::string& path, RawMesh&& raw, LoadStats* stats,
                const ProgressCallback& progress) {
  if (raw.indices.empty()) {
    fail(path, raw.polygon_count > 0 ? "no triangles (only points or lines)" : "no faces");
  }
  report(progress, "checking", kReadShare);
  // SPEC §1: non-finite coordinates are an error, even on a vertex no face uses. Checked before
  // welding, so N is the file's vertex number for PLY, OFF and OBJ (for STL, assimp's: one
  // vertex per face corner).
  for (size_t i = 0; i < raw.positions.size(); ++i) {
    if (!std::isfinite(raw.positions[i])) {
      fail(path, "vertex " + std::to_string(i / 3) + " has a non-finite coordinate");
    }
    // Finite but huge coordinates overflow the float geometry downstream (issue 10, found by
    // tests/data/bad/coords_1e30.obj: every face turned "degenerate", then the camera's lookAt
    // overflowed). Below 1e9 the longest possible edge is 2e9, so the squared length of a face's
    // cross product (at most 3 * (8e18)^2) and every squared distance stay finite.
    if (std::fabs(raw.positions[i]) > kMaxCoordinate) {
      fail(path, "vertex " + std::to_string(i / 3) + " has coordinate " +
                     io::formatNumber(raw.positions[i]) +
                     ": coordinates too large (the limit is 1e9; areas and normals would overflow "
                     "in single precision), rescale the mesh");
    }
  }
  // Each reader checks its indices as it reads them; this is the net under all of them, which
  // weld() relies on.
  const uint32_t vertex_count = static_cast<uint32_t>(raw.positions.size() / 3);
  for (size_t i = 0; i < raw.indices.size(); ++i) {
    if (raw.indices[i] >= vertex_count) {
      fail(path, "face " + std::to_string(i / 3) + " has vertex index " +
                     std::to_string(raw.indices[i]) + " out of range (" +
                     std::to_string(vertex_count) + " vertices)");
    }
  }

  report(progress, "welding", kCheckShare);
  LoadStats local_stats;
  local_stats.warnings = std::move(raw.warnings);
  Mesh mesh = io::weldRaw(std::move(raw), local_stats);
  if (stats != nullptr) *stats = local_stats;
  report(progress, "done", 1.0f);
  return mesh;
}

// The triangles of io::readGlb as the other readers give them.
RawMesh fromGltf(io::GltfTriangles&& t) {
  RawMesh raw;
  raw.positions = std::move(t.positions);
  raw.indices = std::move(t.indices);
  raw.polygon_count = t.polygon_count;
  raw.point_line_count = t.point_line_count;
  raw.vertex_colors = std::move(t.vertex_colors);
  raw.vertex_uvs = std::move(t.vertex_uvs);
  raw.face_texture = std::move(t.face_texture);
  if (!raw.face_texture.empty()) raw.face_texture.resize(raw.indices.size() / 3, kNoTexture);
  raw.textures = std::move(t.textures);
  raw.warnings = std::move(t.warnings);
  return raw;
}

}  // namespace

namespace {

// Extensions of mesh formats that assimp reads and GDAL has no raster for: such files are not
// shown to GDAL (loading libgdal and asking its drivers costs about 60 ms).
bool meshExtension(const std::string& ext) {
  static constexpr std::string_view kMesh[] = {
      ".stl",     ".gltf", ".glb",     ".fbx", ".dae",  ".3ds", ".x",   ".x3d",
      ".blend",   ".3mf",  ".amf",     ".ac",  ".ase",  ".b3d", ".cob", ".dxf",
      ".ifc",     ".irr",  ".irrmesh", ".lwo", ".lws",  ".lxo", ".md2", ".md3",
      ".md5mesh", ".mdl",  ".ms3d",    ".nff", ".ogex", ".q3o", ".smd", ".xgl"};
  return std::find(std::begin(kMesh), std::end(kMesh), ext) != std::end(kMesh);
}

Mesh loadDem(const std::string& path, const LoadOptions& options, LoadStats* stats,
             const ProgressCallback& progress) {
  LoadStats local;
  local.is_dem = true;
  Mesh mesh = io::readDem(path, options, local.dem, local.warnings, progress);
  local.input_vertices = mesh.vertexCount();
  if (stats != nullptr) *stats = std::move(local);
  report(progress, "done", 1.0f);
  return mesh;
}

}  // namespace

Mesh loadMesh(const std::string& path, LoadStats* stats, const ProgressCallback& progress) {
  return loadMesh(path, LoadOptions{}, stats, progress);
}

Mesh loadMesh(const std::string& path, const LoadOptions& options, LoadStats* stats,
              const ProgressCallback& progress) {
  const uintmax_t file_size = io::checkReadableFile(path);
  report(progress, "reading", 0.0f);
  const std::string ext = lowerExtension(path);
  // The commands send a file with the .aer magic to readAer; one named .aer that lands here has
  // lost its magic (issue 10: "unknown mesh format '.aer'" did not say the file is damaged).
  if (ext == ".aer") {
    fail(path, "corrupted or not an aer file (it does not start with the aer magic)");
  }
  const std::string prefix = io::readPrefix(
      path, static_cast<size_t>(std::min<uintmax_t>(file_size, io::kMaxPlyHeaderBytes)));
  if (const Reader* reader = ownReader(ext, prefix)) {
    const io::FileBytes file(path, file_size);
    return finishLoad(path, reader->read(path, file.view(), progress), stats, progress);
  }
  // SPEC §10: a raster GDAL recognises by its content (GeoTIFF, ASCII grid, .hgt, VRT, ...).
  if (!meshExtension(ext) && io::claimsRaster(path)) return loadDem(path, options, stats, progress);
  // assimp 5.2 reads neither quantised nor meshopt-compressed glTF (aer export's, gltfpack's).
  if (ext == ".glb") {
    const std::string needs = io::gltfExtensionAssimpLacks(path, file_size);
    if (needs == "EXT_meshopt_compression" || needs == "KHR_mesh_quantization") {
      const io::FileBytes file(path, file_size);
      return finishLoad(path, fromGltf(io::readGlb(path, file.view())), stats, progress);
    }
  }
  return finishLoad(path, io::readAssimp(path, file_size, nullptr), stats, progress);
}

Mesh loadMeshFromMemory(std::string_view bytes, const std::string& extension,
                        const std::string& name, LoadStats* stats) {
  std::string ext = lowerExtension(
      "x" + (extension.empty() || extension[0] == '.' ? extension : "." + extension));
  if (bytes.empty()) fail(name, "empty file");
  const io::NoFilesBeside no_files;  // SPEC §11: its textures and materials are not read
  if (const Reader* reader = ownReader(ext, bytes.substr(0, io::kMaxPlyHeaderBytes)))
    return finishLoad(name, reader->read(name, bytes, {}), stats, {});
  if (ext == ".stl") return finishLoad(name, io::readAssimp(name, bytes.size(), &bytes), stats, {});
  if (ext == ".glb") return finishLoad(name, fromGltf(io::readGlb(name, bytes)), stats, {});
  fail(name, "cannot read '" + ext +
                 "' from memory (PLY, OFF, OBJ, STL and GLB can be; load the file instead)");
}

}  // namespace aer
