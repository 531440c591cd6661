// The Python module `aer` (pybind11, numpy arrays in and out): load, bake, open/save .aer files,
// render headless through EGL and compute a frame's blend, with aer's own messages as exceptions.
// Arrays handed out are views of the C++ objects' storage (kept alive by them), not copies; arrays
// taken in are copied once into aer's flat layout (float32 positions, uint32 indices). The GIL is
// released while a mesh loads, a bake runs or a frame renders.
#include <pybind11/eval.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cstring>
#include <filesystem>
#include <glm/geometric.hpp>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "aer/bake.hpp"
#include "aer/camera.hpp"
#include "aer/error.hpp"
#include "aer/gltf.hpp"
#include "aer/image.hpp"
#include "aer/io.hpp"
#include "aer/map.hpp"
#include "aer/render.hpp"
#include "aer/version.hpp"
#include "aer/weights.hpp"

namespace py = pybind11;

namespace {

using MeshPtr = std::shared_ptr<aer::Mesh>;
using BakePtr = std::shared_ptr<aer::Bake>;

// A numpy view of a vector owned by `owner` (no copy): shape rows x cols (cols 0: one dimension).
template <class T>
py::array view(const std::vector<T>& data, size_t rows, size_t cols, py::handle owner) {
  std::vector<py::ssize_t> shape{py::ssize_t(rows)};
  std::vector<py::ssize_t> strides{py::ssize_t(sizeof(T) * (cols == 0 ? 1 : cols))};
  if (cols != 0) {
    shape.push_back(py::ssize_t(cols));
    strides.push_back(py::ssize_t(sizeof(T)));
  }
  py::array out(py::dtype::of<T>(), shape, strides, data.data(), owner);
  // Read-only: the C++ object's invariants (checked once) hold for as long as it lives.
  out.attr("setflags")(py::arg("write") = false);
  return out;
}

// A mesh's arrays as views kept alive by `owner` (the Mesh or the Bake holding it).
constexpr const char* kVerticesDoc = "(n, 3) float32, read-only view";
constexpr const char* kFacesDoc = "(m, 3) uint32, read-only view";
py::array verticesView(const aer::Mesh& mesh, py::handle owner) {
  return view(mesh.positions, mesh.vertexCount(), 3, owner);
}
py::array facesView(const aer::Mesh& mesh, py::handle owner) {
  return view(mesh.indices, mesh.faceCount(), 3, owner);
}

// (n, 3) arrays into a Mesh; shapes and dtypes that cannot be one are ValueError.
aer::Mesh meshFromArrays(const py::array& vertices, const py::array& faces) {
  if (vertices.ndim() != 2 || vertices.shape(1) != 3)
    throw py::value_error("vertices must be an (n, 3) array of coordinates");
  if (faces.ndim() != 2 || faces.shape(1) != 3)
    throw py::value_error("faces must be an (m, 3) array of vertex indices");
  const char vkind = vertices.dtype().kind();
  if (vkind != 'f' && vkind != 'i' && vkind != 'u')
    throw py::value_error("vertices must hold numbers");
  const char kind = faces.dtype().kind();
  if (kind != 'i' && kind != 'u') throw py::value_error("faces must be an integer array");
  const auto v = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(vertices);
  const auto f64 = py::array_t<int64_t, py::array::c_style | py::array::forcecast>::ensure(faces);
  if (!v || !f64) throw py::value_error("vertices and faces must be numeric arrays");
  aer::Mesh mesh;
  mesh.positions.assign(v.data(), v.data() + v.size());
  const int64_t n = int64_t(v.shape(0));
  mesh.indices.resize(size_t(f64.size()));
  const int64_t* f = f64.data();
  for (py::ssize_t i = 0; i < f64.size(); ++i) {
    if (f[i] < 0 || f[i] >= n)
      throw py::value_error("faces[" + std::to_string(i / 3) + "] names vertex " +
                            std::to_string(f[i]) + ", out of range (" + std::to_string(n) +
                            " vertices)");
    mesh.indices[size_t(i)] = uint32_t(f[i]);
  }
  mesh.validate();  // non-finite coordinates, no faces: aer::Error
  return mesh;
}

aer::Style styleOf(const std::string& name) {
  try {
    return aer::parseStyle(name);
  } catch (const aer::Error& e) {
    throw py::value_error(e.what());
  }
}

glm::vec3 vec3Of(const py::handle& value, const char* what) {
  const auto seq = value.cast<std::vector<float>>();
  if (seq.size() != 3) throw py::value_error(std::string(what) + " must have 3 components");
  return {seq[0], seq[1], seq[2]};
}

// up: "x", "-y", ... or a 3-sequence.
glm::vec3 upOf(const py::handle& value) {
  if (py::isinstance<py::str>(value)) {
    try {
      return aer::parseUpAxis(value.cast<std::string>());
    } catch (const aer::Error& e) {
      throw py::value_error(e.what());
    }
  }
  const glm::vec3 up = vec3Of(value, "up");
  const float length = glm::length(up);
  if (!(length > 0.0f) || !std::isfinite(length))
    throw py::value_error("up must be a non-zero vector");
  return up / length;
}

aer::BakeParams bakeParamsOf(const std::string& style, const py::object& up,
                             const py::kwargs& options) {
  aer::BakeParams p = aer::defaultBakeParams(styleOf(style));
  p.up = up.is_none() ? glm::vec3(0, 0, 1) : upOf(up);
  p.key_light = aer::keyLightForUp(p.up);
  for (const auto& [key_handle, value] : options) {
    const std::string key = key_handle.cast<std::string>();
    if (key == "zenith")
      p.zenith_deg = value.cast<float>();
    else if (key == "base_angle")
      p.hierarchy.base_angle_deg = value.cast<float>();
    else if (key == "level_angle")
      p.hierarchy.level_angle_deg = value.cast<float>();
    else if (key == "smooth_angle")
      p.hierarchy.smooth_angle_deg = value.cast<float>();
    else if (key == "dominant_fraction")
      p.hierarchy.dominant_fraction = value.cast<float>();
    else if (key == "levels")
      p.hierarchy.levels = value.cast<uint32_t>();
    else if (key == "seed")
      p.hierarchy.seed = value.cast<uint64_t>();
    else if (key == "base_faces")
      p.hierarchy.span_base_faces = value.cast<uint32_t>();
    else if (key == "top_patches")
      p.hierarchy.span_top_patches = value.cast<uint32_t>();
    else if (key == "key_light")
      p.key_light = vec3Of(value, "key_light");
    else if (key == "cast_shadows")
      p.cast_shadows = value.cast<bool>();
    else if (key == "smooth_rule") {
      try {
        p.smooth_rule = aer::parseSmoothRule(value.cast<std::string>());
      } catch (const aer::Error& e) {
        throw py::value_error(e.what());
      }
    } else if (key == "tone_floor")
      p.adaptive.floor = value.cast<float>();
    else if (key == "tone_mid")
      p.adaptive.mid = value.cast<float>();
    else if (key == "contrast")
      p.adaptive.contrast = value.cast<float>();
    else if (key == "contrast_top")
      p.adaptive.contrast_top = value.cast<float>();
    else if (key == "gain_max")
      p.adaptive.gain_max = value.cast<float>();
    else if (key == "detail_lag")
      p.adaptive.detail_lag = value.cast<uint32_t>();
    else
      throw py::type_error("bake() got an unexpected keyword argument '" + key + "'");
  }
  try {
    aer::validateBakeParams(p);
  } catch (const aer::Error& e) {
    throw py::value_error(e.what());
  }
  return p;
}

BakePtr bakeOf(aer::Mesh mesh, const aer::BakeParams& params) {
  auto bake = std::make_shared<aer::Bake>();
  {
    py::gil_scoped_release release;
    *bake = aer::bakeMesh(mesh, params);
  }
  return bake;
}

// What render and weights take: a Bake, a Mesh (baked with the given style) or a (vertices,
// faces) pair.
BakePtr bakeFromInput(const py::object& input, const std::string& style) {
  if (py::isinstance<aer::Bake>(input)) return input.cast<BakePtr>();
  const aer::BakeParams params = bakeParamsOf(style, py::none(), py::kwargs());
  if (py::isinstance<aer::Mesh>(input)) return bakeOf(*input.cast<MeshPtr>(), params);
  if (py::isinstance<py::tuple>(input) && py::len(input) == 2) {
    const py::tuple pair = input.cast<py::tuple>();
    return bakeOf(meshFromArrays(pair[0].cast<py::array>(), pair[1].cast<py::array>()), params);
  }
  throw py::value_error("expected an aer.Bake, an aer.Mesh or a (vertices, faces) pair");
}

void sizeOf(const py::object& size, uint32_t& width, uint32_t& height) {
  const auto wh = size.cast<std::vector<int64_t>>();
  if (wh.size() != 2 || wh[0] < 1 || wh[1] < 1 || wh[0] > 16384 || wh[1] > 16384)
    throw py::value_error("size must be (width, height), each 1 to 16384 pixels");
  width = uint32_t(wh[0]);
  height = uint32_t(wh[1]);
}

// camera: None (the orbit: azimuth, elevation, distance, whose default frames the whole model),
// a path to a camera JSON file (aer render --save-camera) or a dict of the same keys.
aer::Camera cameraOf(const aer::Bake& bake, const py::object& camera, uint32_t width,
                     uint32_t height, float azimuth, float elevation, const py::object& distance,
                     float fov, const py::object& up, const std::string& projection) {
  aer::CameraPose pose;
  try {
    if (camera.is_none()) {
      aer::OrbitParams orbit;
      orbit.azimuth_deg = azimuth;
      orbit.elevation_deg = elevation;
      orbit.fov_deg = fov;
      orbit.distance = distance.is_none() ? aer::framingDistance(fov, float(width) / float(height))
                                          : distance.cast<float>();
      orbit.up = up.is_none() ? bake.params.up : upOf(up);
      orbit.projection = aer::parseProjection(projection);
      pose = aer::orbitPose(bake.sphere, orbit);
    } else if (py::isinstance<py::str>(camera) || py::hasattr(camera, "__fspath__")) {
      pose =
          aer::loadCameraPose(py::module_::import("os").attr("fspath")(camera).cast<std::string>());
    } else if (py::isinstance<py::dict>(camera)) {
      const std::string json =
          py::module_::import("json").attr("dumps")(camera).cast<std::string>();
      pose = aer::cameraPoseFromJson(json, "camera");
    } else {
      throw py::value_error("camera must be None, a camera file path or a dict");
    }
    return aer::makeCamera(pose, bake.sphere);
  } catch (const aer::Error& e) {
    throw py::value_error(e.what());
  }
}

aer::WeightParams weightParamsOf(const std::string& weight) {
  aer::WeightParams params;
  try {
    params.scale = aer::parseWeightScale(weight);
  } catch (const aer::Error& e) {
    throw py::value_error(std::string("weight ") + e.what());
  }
  return params;
}

// One headless context per Python thread (an EGL context is current on one thread at a time),
// made on first use and kept; each render uploads its bake to a renderer of its own.
aer::GlContext& threadContext() {
  thread_local std::unique_ptr<aer::GlContext> context;
  if (!context) context = aer::createHeadlessContext();
  context->makeCurrent();
  return *context;
}

// A map's grey or alpha plane (height * width bytes, rows first) as a (height, width) array.
py::array_t<uint8_t> planeOf(const std::vector<uint8_t>& v, uint32_t height, uint32_t width) {
  py::array_t<uint8_t> a({py::ssize_t(height), py::ssize_t(width)});
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

// A GridCore as bytes for the processes of a map's tiles (Dask pickles them): little-endian
// fields in order, arrays with their lengths. coreOfBytes raises ValueError on bytes that are not
// one.
template <typename T>
void putArray(std::string& out, const std::vector<T>& v) {
  const uint64_t n = v.size();
  out.append(reinterpret_cast<const char*>(&n), sizeof n);
  out.append(reinterpret_cast<const char*>(v.data()), n * sizeof(T));
}
template <typename T>
void putValue(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}
std::string coreBytes(const aer::GridCore& c) {
  std::string out = "AERCORE1";
  putValue(out, c.level_count);
  putArray(out, c.tilt_counts);
  putArray(out, c.parts.centroid);
  putArray(out, c.parts.vector_area);
  putArray(out, c.parts.face_count);
  putArray(out, c.parts.area);
  putArray(out, c.parts.level_area);
  putValue(out, c.face_area);
  putValue(out, c.face_count);
  return out;
}
aer::GridCore coreOfBytes(const std::string& bytes) {
  size_t at = 8;
  const auto bad = [] { throw py::value_error("not the bytes of map_tile_summary"); };
  if (bytes.compare(0, 8, "AERCORE1") != 0) bad();
  const auto value = [&](auto& v) {
    if (bytes.size() - at < sizeof v) bad();
    std::memcpy(&v, bytes.data() + at, sizeof v);
    at += sizeof v;
  };
  const auto array = [&](auto& v) {
    uint64_t n = 0;
    value(n);
    using T = typename std::remove_reference_t<decltype(v)>::value_type;
    if (n > (bytes.size() - at) / sizeof(T)) bad();
    v.resize(n);
    std::memcpy(v.data(), bytes.data() + at, n * sizeof(T));
    at += n * sizeof(T);
  };
  aer::GridCore c;
  value(c.level_count);
  array(c.tilt_counts);
  array(c.parts.centroid);
  array(c.parts.vector_area);
  array(c.parts.face_count);
  array(c.parts.area);
  array(c.parts.level_area);
  value(c.face_area);
  value(c.face_count);
  c.parts.level_count = c.level_count;
  const size_t parts = c.parts.face_count.size();
  if (at != bytes.size() || c.tilt_counts.size() != size_t(c.level_count) * aer::kGridTiltBins ||
      c.parts.centroid.size() != 3 * parts || c.parts.vector_area.size() != 3 * parts ||
      c.parts.area.size() != parts || c.parts.level_area.size() != c.level_count)
    bad();
  return c;
}

// aer.map's and aer.map_tile's method and weight curve; ValueError for a bad one.
aer::RenderParams mapParamsOf(const std::string& method, const std::string& weight) {
  aer::RenderParams params;
  try {
    params.method = aer::parseMethod(method);
  } catch (const aer::Error& e) {
    throw py::value_error(e.what());
  }
  params.weights = weightParamsOf(weight);
  return params;
}

py::dict weightsDict(const aer::FrameWeights& w) {
  py::dict d;
  d["levels"] = w.level_blend;
  d["view"] = w.view_blend;
  d["level_weights"] = w.level_weight;
  d["view_weight"] = w.view_weight;
  d["level_areas"] = w.level_area;
  d["view_area"] = w.view_area;
  d["all_zero"] = w.all_zero;
  d["gains"] = w.gains;
  d["bound"] = w.bound;
  d["exposure"] = w.exposure;
  d["bright_share"] = w.bright_share;
  return d;
}

py::dict statsOf(const aer::Bake& bake) {
  const aer::EnhancementBytes bytes = aer::enhancementBytes(bake);
  const double faces = bake.mesh.faceCount();
  py::dict d;
  d["vertices"] = bake.mesh.vertexCount();
  d["faces"] = bake.mesh.faceCount();
  d["levels"] = bake.levelCount();
  d["style"] = aer::styleName(bake.params.style);
  d["shading_bytes"] = bytes.shading;
  d["summary_bytes"] = bytes.summaries;
  d["enhancement_bytes_per_face"] = double(bytes.shading + bytes.summaries) / faces;
  d["source_hash"] = bake.source_hash;
  d["sphere"] = py::make_tuple(
      py::make_tuple(bake.sphere.center.x, bake.sphere.center.y, bake.sphere.center.z),
      bake.sphere.radius);
  d["up"] = aer::upAxisText(bake.params.up);
  return d;
}

}  // namespace

PYBIND11_MODULE(aer, m) {
  m.doc() =
      "aer: adaptive enhancement rendering of triangle meshes (Wang et al. 2013 and aer's adaptive "
      "style).\n\n"
      "    import aer, numpy as np\n"
      "    bake = aer.bake(vertices, faces)          # (n, 3) float, (m, 3) int\n"
      "    image = aer.render(bake, size=(512, 512))  # (512, 512, 3) uint8\n\n"
      "Errors in the data or the files are aer.Error (the message of the aer command line); bad "
      "arguments are ValueError or TypeError.";
  m.attr("__version__") = aer::kVersion;
  // aer::Error (bad data, files) -> aer.Error, a RuntimeError, with aer's message.
  auto& error = py::register_exception<aer::Error>(m, "Error", PyExc_RuntimeError);
  error.attr("__doc__") =
      "aer's errors in the data or the files (a mesh or .aer that cannot be read, a mesh that is "
      "not "
      "valid), with the message the aer command line prints.";

  py::class_<aer::Mesh, MeshPtr>(
      m, "Mesh",
      "A triangle mesh as aer holds it: float32 vertices, uint32 faces (counter-clockwise), "
      "optional per-face feature tags (0 none, 1 small, 2 mid, 3 large).")
      .def(py::init([](const py::array& vertices, const py::array& faces) {
             return std::make_shared<aer::Mesh>(meshFromArrays(vertices, faces));
           }),
           py::arg("vertices"), py::arg("faces"),
           "From (n, 3) coordinates and (m, 3) vertex indices (copied).")
      .def_property_readonly(
          "vertices",
          [](py::object self) { return verticesView(self.cast<const aer::Mesh&>(), self); },
          kVerticesDoc)
      .def_property_readonly(
          "faces", [](py::object self) { return facesView(self.cast<const aer::Mesh&>(), self); },
          kFacesDoc)
      .def_property_readonly(
          "features",
          [](py::object self) -> py::object {
            const auto& mm = self.cast<const aer::Mesh&>();
            if (mm.face_feature.empty()) return py::none();
            return view(mm.face_feature, mm.faceCount(), 0, self);
          },
          "(m,) uint8 feature tags, or None")
      .def("__repr__", [](const aer::Mesh& mm) {
        return "<aer.Mesh " + std::to_string(mm.vertexCount()) + " vertices, " +
               std::to_string(mm.faceCount()) + " faces>";
      });

  py::class_<aer::Bake, BakePtr>(
      m, "Bake",
      "A baked mesh (aer bake): the mesh, its per-level shading, summaries and the "
      "parameters that made it.")
      .def_property_readonly(
          "mesh", [](const aer::Bake& b) { return std::make_shared<aer::Mesh>(b.mesh); },
          "a copy of the baked mesh")
      .def_property_readonly(
          "vertices",
          [](py::object self) { return verticesView(self.cast<const aer::Bake&>().mesh, self); },
          kVerticesDoc)
      .def_property_readonly(
          "faces",
          [](py::object self) { return facesView(self.cast<const aer::Bake&>().mesh, self); },
          kFacesDoc)
      .def_property_readonly("level_count", &aer::Bake::levelCount, "the number of levels built")
      .def_property_readonly(
          "shading",
          [](py::object self) {
            const auto& b = self.cast<const aer::Bake&>();
            py::list levels;
            for (const aer::LevelShading& s : b.shading)
              levels.append(view(s.value, s.value.size(), 0, self));
            return levels;
          },
          "one uint8 array per level, finest first: per vertex (adaptive style) or per face "
          "(paper)")
      .def_property_readonly(
          "levels",
          [](const aer::Bake& b) {
            py::list out;
            for (uint32_t l = 0; l < b.levelCount(); ++l) {
              py::dict d;
              d["level"] = l + 1;
              d["patches"] = b.summary[l].patch_count;
              d["dominant_min"] = b.summary[l].dominant_min;
              d["dominant_max"] = b.summary[l].dominant_max;
              d["dominant_patches"] = b.summary[l].dominant_count;
              d["exposure"] = b.shading[l].exposure;
              d["shadow_fraction"] = b.shading[l].shadow_fraction;
              out.append(d);
            }
            return out;
          },
          "per level (finest first): patches, dominant interval, exposure or gain, shadow fraction")
      .def_property_readonly("stats", &statsOf,
                             "vertices, faces, levels, style, bytes, bounding sphere, up")
      .def_property_readonly(
          "style", [](const aer::Bake& b) { return std::string(aer::styleName(b.params.style)); },
          "'adaptive' or 'paper'")
      .def(
          "save",
          [](const aer::Bake& b, const std::filesystem::path& file) {
            const std::string path = file.string();
            py::gil_scoped_release release;
            aer::writeAer(path, b);
          },
          py::arg("path"), "Writes the .aer file (atomically), as aer bake does.")
      .def(
          "export",
          [](const aer::Bake& b, const std::filesystem::path& file, bool compress) {
            const std::string path = file.string();
            const std::string ext = aer::lowerExtension(path);
            if (ext != ".glb" && ext != ".html" && ext != ".htm")
              throw py::value_error(path + ": export writes .glb (glTF) or .html (web viewer)");
            py::gil_scoped_release release;
            aer::WebExportParams params;
            params.compress = compress;
            params.name = std::filesystem::path(path).stem().string();
            aer::writeWebExport(path, b, params);
          },
          py::arg("path"), py::kw_only(), py::arg("compress") = true,
          "Writes the bake for the web, as aer export does: a glTF binary (.glb; compress=False "
          "for plain floats) or a self-contained WebGL2 viewer page (.html). The adaptive style "
          "only (aer.Error for the paper style).")
      .def("__repr__", [](const aer::Bake& b) {
        return "<aer.Bake " + std::string(aer::styleName(b.params.style)) + ", " +
               std::to_string(b.mesh.faceCount()) + " faces, " + std::to_string(b.levelCount()) +
               " levels>";
      });

  m.def(
      "load",
      [](const std::filesystem::path& file, double z_scale) {
        const std::string path = file.string();
        auto mesh = std::make_shared<aer::Mesh>();
        py::gil_scoped_release release;
        *mesh = aer::loadMesh(path, aer::LoadOptions{.z_scale = z_scale});
        return mesh;
      },
      py::arg("path"), py::kw_only(), py::arg("z_scale") = 1.0,
      "Loads a mesh file (PLY, OBJ, OFF, STL, glTF, ...) or a DEM raster GDAL reads (GeoTIFF, "
      "ASCII grid, ...: SPEC §10, heights times z_scale) as aer does. Raises aer.Error.");

  m.def(
      "bake",
      [](const py::object& vertices, const py::object& faces, const std::string& style,
         const py::object& up, const py::kwargs& options) {
        const aer::BakeParams params = bakeParamsOf(style, up, options);
        if (py::isinstance<aer::Mesh>(vertices)) {
          if (!faces.is_none()) throw py::value_error("bake(mesh) takes no faces");
          return bakeOf(*vertices.cast<MeshPtr>(), params);
        }
        if (faces.is_none()) throw py::value_error("bake(vertices, faces): faces missing");
        return bakeOf(meshFromArrays(vertices.cast<py::array>(), faces.cast<py::array>()), params);
      },
      py::arg("vertices"), py::arg("faces") = py::none(), py::kw_only(),
      py::arg("style") = "adaptive", py::arg("up") = py::none(),
      "bake(vertices, faces, *, style='adaptive', up='z', **options) or bake(mesh, ...): the whole "
      "precompute "
      "(aer bake). options, as aer bake's: zenith, base_angle, levels, seed, key_light, "
      "base_faces, top_patches, "
      "tone_floor, tone_mid, contrast, contrast_top, gain_max, detail_lag (adaptive); level_angle, "
      "smooth_angle, "
      "dominant_fraction, smooth_rule, cast_shadows (paper). Out-of-range values raise "
      "ValueError.");

  m.def(
      "open",
      [](const std::filesystem::path& file) {
        const std::string path = file.string();
        auto bake = std::make_shared<aer::Bake>();
        py::gil_scoped_release release;
        *bake = aer::readAer(path);
        return bake;
      },
      py::arg("path"), "Reads a .aer file. Raises aer.Error on a missing, damaged or older file.");

  m.def(
      "render",
      [](const py::object& input, const py::object& camera, const py::object& size,
         const std::string& method, const std::string& style, float azimuth, float elevation,
         const py::object& distance, float fov, const py::object& up, const std::string& projection,
         uint32_t ssaa, const std::string& weight, bool colour) {
        const BakePtr bake = bakeFromInput(input, style);
        aer::RenderParams params;
        params.colour = colour;  // SPEC §11: the model's own colours and textures
        sizeOf(size, params.width, params.height);
        try {
          params.method = aer::parseMethod(method);
        } catch (const aer::Error& e) {
          throw py::value_error(e.what());
        }
        if (ssaa < 1 || ssaa > 8 || uint64_t(params.width) * ssaa > 16384 ||
            uint64_t(params.height) * ssaa > 16384)
          throw py::value_error(
              "ssaa must be 1 to 8 and keep the render within 16384 pixels per side");
        params.ssaa = ssaa;
        params.weights = weightParamsOf(weight);
        const aer::Camera cam = cameraOf(*bake, camera, params.width, params.height, azimuth,
                                         elevation, distance, fov, up, projection);
        aer::Image image;
        {
          py::gil_scoped_release release;
          aer::GlContext& context = threadContext();
          aer::Renderer renderer(context);
          renderer.upload(*bake);
          aer::prepareMethod(renderer, *bake, params.method, params.exaggerated);
          image = renderer.render(cam, params);
        }
        py::array_t<uint8_t> out(
            {py::ssize_t(image.height), py::ssize_t(image.width), py::ssize_t(3)});
        uint8_t* o = out.mutable_data();
        for (size_t p = 0; p < size_t(image.width) * image.height; ++p)
          for (int c = 0; c < 3; ++c) o[3 * p + c] = image.rgba[4 * p + c];
        return out;
      },
      py::arg("bake"), py::arg("camera") = py::none(), py::arg("size") = py::make_tuple(512, 512),
      py::arg("method") = "aer", py::arg("style") = "adaptive", py::arg("azimuth") = 30.0f,
      py::arg("elevation") = 30.0f, py::arg("distance") = py::none(), py::arg("fov") = 40.0f,
      py::arg("up") = py::none(), py::arg("projection") = "perspective", py::arg("ssaa") = 1,
      py::arg("weight") = "default", py::arg("colour") = true,
      "render(bake_or_mesh, camera=None, size=(512, 512), method='aer', ...) -> (height, width, 3) "
      "uint8.\n"
      "Headless (EGL), the image aer render draws for the same camera: camera is None (the orbit "
      "of azimuth, "
      "elevation, distance in bounding radii, whose default frames the whole model; up: the "
      "bake's), a camera "
      "JSON path or a dict {eye, target, up, fov_deg}. A Mesh or (vertices, faces) is baked first "
      "in `style`. "
      "method: aer, lambert, exaggerated or radiance-scaling. colour: multiply by the model's own "
      "colours and textures where it has them (SPEC §11); False draws grey.");

  m.def(
      "map",
      [](const std::filesystem::path& dem, const py::object& output, const std::string& method,
         double resolution, bool overviews, double z_scale, const std::string& style, uint32_t ssaa,
         const std::string& weight) {
        aer::RenderParams params = mapParamsOf(method, weight);
        if (ssaa < 1 || ssaa > 8) throw py::value_error("ssaa must be 1 to 8");
        params.ssaa = ssaa;
        const aer::BakeParams bake_params = bakeParamsOf(style, py::none(), py::kwargs());
        const std::string out = output.is_none() ? "" : py::str(output).cast<std::string>();
        if (!out.empty()) aer::checkWritablePath(out);  // before the bake, not after it
        aer::GeoGrid grid;
        aer::MapImage map;
        {
          py::gil_scoped_release release;
          aer::LoadStats stats;
          aer::Mesh mesh =
              aer::loadMesh(dem.string(), aer::LoadOptions{.z_scale = z_scale}, &stats);
          if (!stats.is_dem) throw aer::Error(dem.string() + ": not a DEM raster");
          grid = aer::mapGrid(stats.dem, resolution);
          const aer::Bake bake = aer::bakeMesh(mesh, bake_params);
          aer::GlContext& context = threadContext();
          aer::Renderer renderer(context);
          renderer.upload(bake);
          aer::prepareMethod(renderer, bake, params.method, params.exaggerated);
          map = aer::drawMap(renderer, bake, stats.dem, grid, params);
          if (!out.empty())
            aer::writeMap(out, grid, map.grey, map.alpha,
                          aer::MapWriteOptions{.overviews = overviews});
        }
        py::dict d;
        d["grey"] = planeOf(map.grey, grid.height, grid.width);
        d["alpha"] = planeOf(map.alpha, grid.height, grid.width);
        const double* g = grid.geotransform;
        d["geotransform"] = py::make_tuple(g[0], g[1], g[2], g[3], g[4], g[5]);
        d["crs_wkt"] = grid.crs_wkt;
        d["weights"] = weightsDict(map.weights);
        return d;
      },
      py::arg("dem"), py::arg("output") = py::none(), py::kw_only(), py::arg("method") = "aer",
      py::arg("resolution") = 0.0, py::arg("overviews") = false, py::arg("z_scale") = 1.0,
      py::arg("style") = "adaptive", py::arg("ssaa") = 1, py::arg("weight") = "default",
      "map(dem, output=None, *, method='aer', resolution=0, overviews=False, z_scale=1, ...) -> "
      "dict.\n"
      "The relief map aer map draws (SPEC §10): the DEM raster's top-down orthographic image on "
      "its own grid (or cells of `resolution` CRS units), written to `output` (.tif GeoTIFF or "
      ".png with a world file) when given. Returns {'grey', 'alpha': (height, width) uint8, "
      "'geotransform', 'crs_wkt', 'weights'}. The GIL is released while it loads, bakes and "
      "draws. Raises aer.Error for a file that is not a DEM.");

  // SPEC §10's tiles, for aer.map_tiles below: one tile's core, and the mosaic of the cores.
  // Method aer's tiles share a plan made from every core's summary (SPEC §10), which travels
  // between processes as bytes (coreBytes).
  m.def(
      "map_tile",
      [](const std::string& dem, uint32_t x0, uint32_t y0, uint32_t width, uint32_t height,
         uint32_t overlap, const std::string& method, double z_scale, const std::string& style,
         const std::string& weight, const py::object& cores) {
        const aer::RenderParams params = mapParamsOf(method, weight);
        const aer::BakeParams bake_params = bakeParamsOf(style, py::none(), py::kwargs());
        std::optional<aer::GridCore> merged;
        if (!cores.is_none()) merged = coreOfBytes(cores.cast<std::string>());
        aer::MapImage tile;
        {
          py::gil_scoped_release release;
          std::optional<aer::MapPlan> plan;
          if (merged) plan = aer::mapPlan(*merged, aer::readDemHeader(dem), bake_params, params);
          aer::GlContext& context = threadContext();
          aer::Renderer renderer(context);
          tile = aer::drawMapTile(renderer, dem, aer::MapTile{x0, y0, width, height}, overlap,
                                  aer::LoadOptions{.z_scale = z_scale}, bake_params, params,
                                  plan ? &*plan : nullptr);
        }
        return py::make_tuple(planeOf(tile.grey, height, width),
                              planeOf(tile.alpha, height, width));
      },
      py::arg("dem"), py::arg("x0"), py::arg("y0"), py::arg("width"), py::arg("height"),
      py::arg("overlap"), py::arg("method") = "aer", py::arg("z_scale") = 1.0,
      py::arg("style") = "adaptive", py::arg("weight") = "default", py::arg("cores") = py::none(),
      "map_tile(dem, x0, y0, width, height, overlap, method='aer', ..., cores=None) -> (grey, "
      "alpha): the core x0..x0+width, y0..y0+height (cells) of the DEM's map, its window (the "
      "core and `overlap` cells round it) read, baked and drawn, as aer map --tile draws each "
      "tile; cores: the merged summaries of every tile (map_tile_summary, merge_map_cores), from "
      "which method aer takes the whole map's gains and frame.");
  m.def(
      "map_tile_summary",
      [](const std::string& dem, uint32_t x0, uint32_t y0, uint32_t width, uint32_t height,
         uint32_t overlap, double z_scale, const std::string& style) {
        const aer::BakeParams bake_params = bakeParamsOf(style, py::none(), py::kwargs());
        std::string bytes;
        {
          py::gil_scoped_release release;
          bytes =
              coreBytes(aer::summariseMapTile(dem, aer::MapTile{x0, y0, width, height}, overlap,
                                              aer::LoadOptions{.z_scale = z_scale}, bake_params));
        }
        return py::bytes(bytes);
      },
      py::arg("dem"), py::arg("x0"), py::arg("y0"), py::arg("width"), py::arg("height"),
      py::arg("overlap"), py::arg("z_scale") = 1.0, py::arg("style") = "adaptive",
      "map_tile_summary(dem, x0, y0, width, height, overlap, ...) -> bytes: the first pass of "
      "method aer's tiles (SPEC §10): the core's tilt histograms and blocks.");
  m.def(
      "merge_map_cores",
      [](const py::list& summaries) {
        aer::GridCore merged;
        for (const py::handle& h : summaries) merged.merge(coreOfBytes(h.cast<std::string>()));
        return py::bytes(coreBytes(merged));
      },
      py::arg("summaries"),
      "merge_map_cores(summaries) -> bytes: the tiles' summaries merged, in the order given.");
  m.def(
      "map_overlap",
      [](const std::string& dem, const std::string& method, uint32_t tile,
         const std::string& style) {
        const aer::BakeParams bake_params = bakeParamsOf(style, py::none(), py::kwargs());
        return aer::mapOverlap(aer::readDemHeader(dem), bake_params,
                               mapParamsOf(method, "default").method, tile);
      },
      py::arg("dem"), py::arg("method") = "aer", py::arg("tile") = 1024,
      py::arg("style") = "adaptive",
      "map_overlap(dem, method='aer', tile=1024, style='adaptive') -> int: the overlap (cells) "
      "with which tiles of "
      "the method give the whole map's pixels (aer map --tile's default).");
  m.def(
      "dem_info",
      [](const std::filesystem::path& dem) {
        const aer::DemInfo d = aer::readDemHeader(dem.string());
        py::dict out;
        out["width"] = d.width;
        out["height"] = d.height;
        const double* g = d.geotransform;
        out["geotransform"] = py::make_tuple(g[0], g[1], g[2], g[3], g[4], g[5]);
        out["crs"] = d.crs;
        out["crs_authority"] = d.crs_authority;
        out["crs_wkt"] = d.crs_wkt;
        out["geographic"] = d.geographic;
        return out;
      },
      py::arg("dem"),
      "dem_info(dem) -> dict: the raster's size, geotransform and CRS (its header alone).");
  m.def(
      "check_writable_path",
      [](const std::filesystem::path& path) { aer::checkWritablePath(path.string()); },
      py::arg("path"),
      "check_writable_path(path): raises aer.Error where a map, image or bake could not be "
      "written to path (a missing or unwritable directory, a directory, a device), writing "
      "nothing: what map and map_tiles check before any work.");
  m.def(
      "write_map",
      [](const std::filesystem::path& path, const py::array& grey, const py::array& alpha,
         const py::tuple& geotransform, const std::string& crs_wkt, bool overviews) {
        const auto g8 =
            py::array_t<uint8_t, py::array::c_style | py::array::forcecast>::ensure(grey);
        const auto a8 =
            py::array_t<uint8_t, py::array::c_style | py::array::forcecast>::ensure(alpha);
        if (!g8 || !a8 || g8.ndim() != 2 || a8.ndim() != 2 || g8.shape(0) != a8.shape(0) ||
            g8.shape(1) != a8.shape(1) || geotransform.size() != 6)
          throw py::value_error(
              "write_map: grey and alpha are (height, width) arrays alike and "
              "geotransform has 6 numbers");
        aer::GeoGrid grid;
        grid.height = uint32_t(g8.shape(0));
        grid.width = uint32_t(g8.shape(1));
        for (int i = 0; i < 6; ++i) grid.geotransform[i] = geotransform[size_t(i)].cast<double>();
        grid.crs_wkt = crs_wkt;
        std::vector<uint8_t> gv(g8.data(), g8.data() + g8.size()),
            av(a8.data(), a8.data() + a8.size());
        py::gil_scoped_release release;
        aer::writeMap(path.string(), grid, gv, av, aer::MapWriteOptions{.overviews = overviews});
      },
      py::arg("path"), py::arg("grey"), py::arg("alpha"), py::arg("geotransform"),
      py::arg("crs_wkt") = "", py::arg("overviews") = false,
      "write_map(path, grey, alpha, geotransform, crs_wkt='', overviews=False): writes a map as "
      "aer map does (.tif GeoTIFF, .png with a world file), atomically.");
  // aer.map_tiles, in Python so that Dask can send its task to worker processes by reference
  // (pybind11's functions do not pickle; a module-level Python function of aer does).
  py::exec(R"(
def _map_tile_task(args):
    import aer
    return aer.map_tile(*args)

def _map_summary_task(args):
    import aer
    return aer.map_tile_summary(*args)

def map_tiles(dem, output=None, *, client=None, tile=1024, overlap=None, method="aer",
              z_scale=1.0, style="adaptive", weight="default", overviews=False):
    """map_tiles(dem, output=None, *, client=None, tile=1024, overlap=None, method='aer', ...)
    -> dict: the map aer map --tile draws (SPEC §10): tiles of `tile` cells, each read with
    `overlap` cells round it (default map_overlap's: what the method needs for the whole map's
    pixels), baked and drawn alone, their cores written into one map on the DEM's grid; method
    aer first summarises every tile and draws them with the merged summary. `output` (.tif,
    .png) written when given. With a dask.distributed Client the tiles run on its workers
    (processes or machines that can read `dem` at the same path and import aer); the same bytes
    as without one. Returns {'grey', 'alpha', 'geotransform', 'crs_wkt', 'tiles'}."""
    import aer
    import numpy as np
    if output is not None:
        aer.check_writable_path(output)  # before the tiles, not after them
    info = aer.dem_info(dem)
    w, h = info["width"], info["height"]
    if tile < 2:
        raise ValueError("tile must be at least 2 cells")
    ov = aer.map_overlap(str(dem), method, tile, style) if overlap is None else int(overlap)
    cores = [(x, y, min(tile, w - x), min(tile, h - y)) for y in range(0, h, tile) for x in range(0, w, tile)]
    run = (lambda f, ts: [f(t) for t in ts]) if client is None else (
        lambda f, ts: client.gather(client.map(f, ts, pure=False)))
    merged = None
    if method == "aer" and style == "adaptive":
        summaries = run(_map_summary_task, [(str(dem), x, y, cw, ch, ov, float(z_scale), style)
                                            for x, y, cw, ch in cores])
        merged = aer.merge_map_cores(summaries)
    tasks = [(str(dem), x, y, cw, ch, ov, method, float(z_scale), style, weight, merged)
             for x, y, cw, ch in cores]
    results = run(_map_tile_task, tasks)
    grey = np.zeros((h, w), np.uint8)
    alpha = np.zeros((h, w), np.uint8)
    for (x, y, cw, ch), (g, a) in zip(cores, results):
        grey[y:y + ch, x:x + cw] = g
        alpha[y:y + ch, x:x + cw] = a
    if output is not None:
        aer.write_map(output, grey, alpha, info["geotransform"], info["crs_wkt"], overviews)
    return {"grey": grey, "alpha": alpha, "geotransform": info["geotransform"],
            "crs_wkt": info["crs_wkt"], "tiles": len(cores)}
)",
           m.attr("__dict__"));

  m.def(
      "weights",
      [](const BakePtr& bake, const py::object& camera, const py::object& size, float azimuth,
         float elevation, const py::object& distance, float fov, const py::object& up,
         const std::string& projection, const std::string& weight) {
        uint32_t width = 0, height = 0;
        sizeOf(size, width, height);
        const aer::Camera cam = cameraOf(*bake, camera, width, height, azimuth, elevation, distance,
                                         fov, up, projection);
        return weightsDict(
            aer::computeFrameWeights(*bake, cam, width, height, weightParamsOf(weight)));
      },
      py::arg("bake"), py::arg("camera") = py::none(), py::arg("size") = py::make_tuple(512, 512),
      py::arg("azimuth") = 30.0f, py::arg("elevation") = 30.0f, py::arg("distance") = py::none(),
      py::arg("fov") = 40.0f, py::arg("up") = py::none(), py::arg("projection") = "perspective",
      py::arg("weight") = "default",
      "The frame's blend (SPEC §5, §8.4, §9) for a camera as render takes it: {'levels': [factor "
      "per level: a share (paper style, weight band) or a gain times its level constant (the "
      "adaptive style, SPEC §9)], 'view': the view light's share (1 with gains), "
      "'level_weights', 'view_weight', 'level_areas', 'view_area', 'all_zero', 'gains', 'bound', "
      "'exposure' and 'bright_share' (SPEC §9: below 1 and above 0 where the surface faces the "
      "camera on the whole, as a DEM from above does)}.");

  m.def(
      "save_image",
      [](const std::filesystem::path& file, const py::array& image) {
        const std::string path = file.string();
        const auto rgb = py::array_t<uint8_t, py::array::c_style>::ensure(image);
        if (!rgb || rgb.ndim() != 3 || rgb.shape(2) != 3 || image.dtype().kind() != 'u' ||
            image.itemsize() != 1)
          throw py::value_error(
              "image must be an (height, width, 3) uint8 array, as render returns");
        aer::Image out;
        out.height = uint32_t(rgb.shape(0));
        out.width = uint32_t(rgb.shape(1));
        out.rgba.resize(size_t(4) * out.width * out.height);
        const uint8_t* in = rgb.data();
        for (size_t p = 0; p < size_t(out.width) * out.height; ++p) {
          for (int c = 0; c < 3; ++c) out.rgba[4 * p + c] = in[3 * p + c];
          out.rgba[4 * p + 3] = 255;
        }
        py::gil_scoped_release release;
        aer::writeImage(path, out);
      },
      py::arg("path"), py::arg("image"),
      "Writes an (h, w, 3) uint8 image as PNG or JPEG by the path's extension (as aer render "
      "does).");

  m.def(
      "version", [] { return aer::versionText("aer"); }, "'aer 0.2.0 (git ...)'");
}
