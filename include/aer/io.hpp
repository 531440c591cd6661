#pragma once
// Reading meshes (assimp) and writing PLY. Errors are aer::Error "<path>: <why>".
// Errors (error.hpp): aer::Error "<path>: <why>" for every problem with a file or its contents;
// nothing else but std::bad_alloc.
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "aer/mesh.hpp"
#include "aer/progress.hpp"

namespace aer {

struct LoadStats {
  uint32_t input_vertices = 0;   // as the file holds them, before welding
  uint32_t welded_vertices = 0;  // removed by welding identical positions
  uint32_t unreferenced_vertices = 0;
  uint32_t polygons_triangulated = 0;
  // What the file holds that was skipped or read another way, one sentence each, without the
  // path (e.g. a PLY header line of no known keyword, which was skipped). The
  // commands print them as "aer: warning: <file>: <text>".
  std::vector<std::string> warnings;
};

// Loads PLY (ascii, binary), OBJ, OFF, STL (ascii, binary), glTF/GLB and anything else assimp
// reads; a .glb that requires KHR_mesh_quantization or EXT_meshopt_compression (`aer export`'s,
// gltfpack's), which assimp cannot read, through aer's own glTF reader. All meshes of the scene are
// merged (their node transforms applied), polygons are fan-triangulated, identical positions
// welded, unreferenced vertices dropped. A PLY face property `feature` (uint8) is read into
// Mesh::face_feature. A PLY header line of no known keyword is skipped with a warning; PLY triangle
// strips (element tristrips, -1 ending a strip) are read as their triangles. Throws aer::Error on a
// missing or unreadable file, unknown format, parse error, empty mesh, non-finite coordinates or
// any beyond +-1e9 (single-precision geometry would overflow), out-of-range indices (in every
// format: a glTF triangle that names a vertex out of range, which assimp drops silently, is found
// by counting). progress (progress.hpp): ("reading", share) as the file is parsed (by bytes for PLY
// and OFF; once for the formats assimp reads), ("checking", ...), ("welding", ...), then ("done",
// 1).
Mesh loadMesh(const std::string& path, LoadStats* stats = nullptr,
              const ProgressCallback& progress = {});

// loadMesh of a file's bytes already in memory (no file is read or written): the format is named
// by `extension` (".ply" or "ply", ".off", ".obj", ".stl", ".glb": aer's own glTF reader for any
// .glb; PLY is also recognised by its first bytes) and `name` stands for the file in messages.
// Throws aer::Error as loadMesh does, and for formats read through assimp other than STL ("cannot
// read '.gltf' from memory ...": a glTF may name files beside it).
Mesh loadMeshFromMemory(std::string_view bytes, const std::string& extension,
                        const std::string& name, LoadStats* stats = nullptr);

// Writes a binary little-endian PLY atomically (temporary file, then rename). Writes the face
// property `feature` when mesh.face_feature is set, per-face colours when face_rgb has
// 3 * faces bytes and per-vertex colours when vertex_rgb has 3 * vertices bytes (uchar red,
// green, blue on each element). Any other non-empty size throws aer::Error and writes nothing.
void writePly(const std::string& path, const Mesh& mesh, const std::vector<uint8_t>& face_rgb = {},
              const std::vector<uint8_t>& vertex_rgb = {});

// The path's extension with its dot, in lower case ("" when it has none): "a/B.PLY" -> ".ply".
std::string lowerExtension(const std::string& path);

// The mesh format aer writes is PLY: throws aer::Error "<path>: aer writes meshes as PLY (.ply),
// not '<ext>'" unless the path ends in .ply (case-insensitive). The commands call it before any
// work; writePly itself writes whatever name it is given.
void requirePlyName(const std::string& path);

// Writes bytes to path atomically: a temporary file beside it, fsync, rename. On any failure
// nothing is left behind and aer::Error names the path.
// progress (progress.hpp) gets ("writing", share of the bytes written) per 16 MB, ("syncing", 1)
// before the fsync and ("done", 1).
void writeFileAtomic(const std::string& path, const void* data, size_t size,
                     const ProgressCallback& progress = {});

// writeFileAtomic for bytes made as they are written: produce calls write(data, n) for each piece
// in order (size: their total, for progress). The same guarantees: an exception from produce or
// progress, or a failed write, leaves nothing behind (and propagates, or becomes the aer::Error).
using ChunkWriter = std::function<void(const void* data, size_t size)>;
void writeFileAtomicStreamed(const std::string& path, uint64_t size,
                             const std::function<void(const ChunkWriter&)>& produce,
                             const ProgressCallback& progress = {});

// A signal that ends the process in the middle of writeFileAtomic would leave its temporary file.
// While a write is in progress its name is kept where removePendingTempFile() finds it (one write
// at a time is tracked: a second, concurrent one is not). removePendingTempFile is async-signal-
// safe (one unlink). installWriteCleanupHandlers() makes SIGINT, SIGTERM and SIGHUP, where their
// action is still the default, remove it and then end the process as they would have (the apps
// call it first thing; a signal that is ignored, e.g. under nohup, stays ignored).
void removePendingTempFile() noexcept;
void installWriteCleanupHandlers();

}  // namespace aer
