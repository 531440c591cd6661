// The renderer: mesh buffers, offscreen targets and one program per method (SPEC §5, §6, §8).
//
// Contents:
//   [Methods]   the registry's names and parsing
//   [Impl]      GL objects of the uploaded bake (offscreen targets: render_target.cpp)
//   [Renderer]  upload, draw, read back, ID pass
//   [Face colours] the viewer's debug views
//
// Baked data. The baked bytes (K per face for the paper style, SPEC §4; K per vertex for the
// adaptive style, SPEC §8.3) travel as one integer vertex attribute, four levels per 32-bit word
// (kMaxLevels = 8: two words at most), and aer.vert.glsl blends them with the frame's weights into
// one varying: the fragment stage of method aer is Lambert plus one multiply-add.
// Per vertex (adaptive), the attribute sits on the mesh's own vertices and the varying is
// interpolated across each face. Per face (paper), it sits on each face's provoking (last)
// vertex and the varying is flat. Reading per-face bytes per fragment by gl_PrimitiveID from a
// storage buffer was measured 1.5-1.7x Lambert's frame time on llvmpipe; gl_PrimitiveID alone
// cost 25%. Giving every face its own provoking vertex needs about F - V duplicated vertices (a
// closed mesh has F = 2V): faces keep their order, their vertices are rotated (same winding) so
// the chosen one is last, and a face whose three vertices already provoke other faces gets a
// copy of one. The copies go after the mesh's own vertices, so Lambert and the ID pass draw the
// Bake's own index buffer over the first V vertices (the baseline pays nothing for aer's
// layout), and face ids are unchanged (the ID pass's gl_PrimitiveID is the Bake's face id).
#include <epoxy/gl.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <glm/gtc/type_ptr.hpp>
#include <glm/trigonometric.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "aer/error.hpp"
#include "aer/render.hpp"
#include "aer/render_target.hpp"
#include "albedo_pass.hpp"
#include "baseline_passes.hpp"
#include "draw_triangles.hpp"
#include "gl_program.hpp"

namespace aer {

// ------------------------------------------------------------------------------------------------
// [Methods]
const char* methodName(Method method) {
  return kMethods[methodIndex(method)].name;
}

size_t methodIndex(Method method) {
  for (size_t i = 0; i < kMethodCount; ++i)
    if (kMethods[i].method == method) return i;
  return 0;  // unreachable: every Method has an entry
}

std::string methodChoices(const char* last_separator) {
  std::string text;
  for (size_t i = 0; i < kMethodCount; ++i) {
    if (i > 0) text += i + 1 == kMethodCount ? last_separator : ", ";
    text += kMethods[i].name;
  }
  return text;
}

Method parseMethod(std::string_view name) {
  for (const MethodInfo& info : kMethods)
    if (name == info.name) return info.method;
  throw Error("unknown method \"" + std::string(name) + "\" (choose " + methodChoices() + ")");
}

// ------------------------------------------------------------------------------------------------
// [Impl]
struct Renderer::Impl {
  GlContext& context;
  gl::Program lambert, aer, face_id, hillshade;
  // textured: u_textured of the AER_ALBEDO programs (SPEC §11), -1 in the grey ones.
  struct LambertUniforms {
    GLint view_projection, eye, albedo, textured = -1;
  } lambert_u{};
  struct HillshadeUniforms {
    GLint view_projection, albedo, multi, light, east, north, sin_altitude, textured = -1;
  } hillshade_u{};
  // SPEC §11: Lambert and the hillshades (and aer's per-vertex programs, AER_ALBEDO) that multiply
  // by the mesh's colours in their own pass, over vao_colour: the albedo pass's split vertices
  // with the mesh's normals, shading and smoothed normals gathered (built when a coloured mesh is
  // uploaded). Exaggerated Shading, Radiance Scaling and the paper style's aer draw grey and take
  // the albedo pass after.
  gl::Program lambert_c, hillshade_c;
  LambertUniforms lambert_cu{};
  HillshadeUniforms hillshade_cu{};
  GLuint vao_colour = 0, colour_normals = 0, colour_shading = 0, colour_smooth = 0;
  glm::vec3 up{0.0f, 0.0f, 1.0f};  // the bake's up axis: the hillshades' ground frame
  struct AerUniforms {
    GLint view_projection, eye, albedo, level_blend, view_blend, depth_axis, face_depth;
    GLint logit, bound, exposure, bright_share, textured;
  };
  AerUniforms aer_u{};
  // The adaptive style's faces without the view light's floor (weights.hpp viewFloorFaces) are
  // drawn by aer_plain (AER_FACE_FLOOR 0): the first aer_plain_indices of indices_aer, whose faces
  // go in face order without the floor, then in face order with it.
  gl::Program aer_plain;
  AerUniforms aer_plain_u{};
  GLsizei aer_plain_indices = 0;
  GLint face_id_view_projection = -1;
  // drawFaceColorsTo (the viewer's debug views): program built on first use, one RGBA8 per face.
  gl::Program face_color;
  GLint face_color_u[4] = {-1, -1, -1, -1};  // u_view_projection, u_eye, u_albedo, u_shade_mix
  GLuint face_colors = 0;

  // vao: the Bake's own indices over the first V vertices (lambert, the ID pass); vao_aer: the
  // rotated indices with one provoking vertex per face and the shading attribute (method aer).
  GLuint vao = 0, vao_aer = 0, positions = 0, normals = 0, indices = 0, indices_aer = 0,
         shading = 0;
  GLuint smooth_normals = 0;
  GLsizei index_count = 0;
  uint32_t level_count = 0;
  uint32_t duplicated_vertices = 0;
  float modulation_mid = 1.0f;          // adaptive style: a level's value on its reference surface
  std::array<float, 256> tone_logit{};  // adaptive style: SPEC §9's logit of each byte value
  WeightParts parts;
  float mean_face_area = 0.0f;
  BoundingSphere sphere;
  uint32_t vertex_count = 0;
  gl::BaselinePasses baselines;  // SPEC §6 exaggerated and radiance-scaling (baseline_passes.cpp)
  gl::AlbedoPass albedo;         // SPEC §11: the mesh's own colours (albedo_pass.cpp)

  gl::RenderTarget color_target, id_target;
  uint32_t last_width = 0, last_height = 0, last_ssaa = 1;

  explicit Impl(GlContext& c) : context(c) {
    color_target.color_format = GL_RGBA8;
    id_target.color_format = GL_R32UI;
  }

  void releaseMesh() {
    albedo.release();
    if (vao_colour != 0) glDeleteVertexArrays(1, &vao_colour);
    for (GLuint* b : {&colour_normals, &colour_shading, &colour_smooth})
      if (*b != 0) glDeleteBuffers(1, b);
    vao_colour = colour_normals = colour_shading = colour_smooth = 0;
    if (face_colors != 0) glDeleteBuffers(1, &face_colors);
    face_colors = 0;
    if (vao != 0) glDeleteVertexArrays(1, &vao);
    if (vao_aer != 0) glDeleteVertexArrays(1, &vao_aer);
    // indices_aer is indices itself for per-vertex shading (upload): deleted once.
    const GLuint buffers[] = {positions, normals,
                              indices,   indices_aer == indices ? 0u : indices_aer,
                              shading,   smooth_normals};
    for (GLuint b : buffers)
      if (b != 0) glDeleteBuffers(1, &b);
    vao = vao_aer = positions = normals = indices = indices_aer = shading = smooth_normals = 0;
    index_count = 0;
    baselines.releaseMesh();
  }
  ~Impl() {
    try {
      context.makeCurrent();
    } catch (...) {
      return;  // context gone: its objects went with it
    }
    releaseMesh();
    color_target.release();
    id_target.release();
  }

  // aer.vert.glsl reads `words` words per face or vertex (AER_WORDS, AER_PER_VERTEX); rebuilt
  // when a bake needs another layout, or a frame the other composite (AER_GAINS: SPEC §9's gains
  // or the band's shares; compiled apart, since a branch on a uniform cost llvmpipe 10% of the
  // frame, both sides evaluated).
  uint32_t aer_words = 0;
  bool aer_per_vertex = false, aer_gains = false, aer_albedo = false;
  void buildAerProgram(uint32_t words, bool per_vertex, bool gains = false, bool colour = false) {
    gains = gains && per_vertex;
    colour = colour && per_vertex;
    if (words == aer_words && per_vertex == aer_per_vertex && gains == aer_gains &&
        colour == aer_albedo && aer.id() != 0)
      return;
    const std::string defines = "#define AER_WORDS " + std::to_string(words) +
                                "\n#define AER_PER_VERTEX " + (per_vertex ? "1" : "0") +
                                "\n#define AER_GAINS " + (gains ? "1" : "0") + "\n" +
                                (colour ? "#define AER_ALBEDO 1\n" : "");
    auto uniforms = [&](const gl::Program& p) {
      return AerUniforms{p.uniform("u_view_projection"),
                         p.uniform("u_eye"),
                         p.uniform("u_albedo"),
                         p.uniform("u_level_blend"),
                         p.uniform("u_view_blend"),
                         per_vertex ? p.uniform("u_depth_axis") : -1,
                         per_vertex ? p.uniform("u_face_depth") : -1,
                         gains ? p.uniform("u_logit") : -1,
                         gains ? p.uniform("u_bound") : -1,
                         gains ? p.uniform("u_exposure") : -1,
                         gains ? p.uniform("u_bright_share") : -1,
                         colour ? p.uniform("u_textured") : -1};
    };
    aer = gl::Program("aer.vert.glsl", "aer.frag.glsl", defines);
    aer_u = uniforms(aer);
    aer_plain = per_vertex ? gl::Program("aer.vert.glsl", "aer.frag.glsl",
                                         defines + "#define AER_FACE_FLOOR 0\n")
                           : gl::Program();
    aer_plain_u = per_vertex ? uniforms(aer_plain) : AerUniforms{};
    aer_words = words;
    aer_per_vertex = per_vertex;
    aer_gains = gains;
    aer_albedo = colour;
  }

  void buildColourPrograms() {
    if (lambert_c.id() != 0) return;
    lambert_c = gl::Program("mesh.vert.glsl", "lambert.frag.glsl", "#define AER_ALBEDO 1\n");
    lambert_cu = {lambert_c.uniform("u_view_projection"), lambert_c.uniform("u_eye"),
                  lambert_c.uniform("u_albedo"), lambert_c.uniform("u_textured")};
    hillshade_c = gl::Program("mesh.vert.glsl", "hillshade.frag.glsl", "#define AER_ALBEDO 1\n");
    hillshade_cu = {hillshade_c.uniform("u_view_projection"),
                    hillshade_c.uniform("u_albedo"),
                    hillshade_c.uniform("u_multi"),
                    hillshade_c.uniform("u_light"),
                    hillshade_c.uniform("u_east"),
                    hillshade_c.uniform("u_north"),
                    hillshade_c.uniform("u_sin_altitude"),
                    hillshade_c.uniform("u_textured")};
  }

  FrameWeights drawInto(GLuint framebuffer, uint32_t viewport_w, uint32_t viewport_h,
                        const Camera& camera, const RenderParams& params);
};

Renderer::Renderer(GlContext& context) : impl_(std::make_unique<Impl>(context)) {
  context.makeCurrent();
  if (!epoxy_is_desktop_gl() || epoxy_gl_version() < 45) {
    throw Error("the renderer needs OpenGL 4.5 core; this context has " +
                std::to_string(epoxy_gl_version() / 10) + "." +
                std::to_string(epoxy_gl_version() % 10));
  }
  Impl& r = *impl_;
  r.lambert = gl::Program("mesh.vert.glsl", "lambert.frag.glsl");
  r.lambert_u = {r.lambert.uniform("u_view_projection"), r.lambert.uniform("u_eye"),
                 r.lambert.uniform("u_albedo")};
  r.hillshade = gl::Program("mesh.vert.glsl", "hillshade.frag.glsl");
  r.hillshade_u = {r.hillshade.uniform("u_view_projection"),
                   r.hillshade.uniform("u_albedo"),
                   r.hillshade.uniform("u_multi"),
                   r.hillshade.uniform("u_light"),
                   r.hillshade.uniform("u_east"),
                   r.hillshade.uniform("u_north"),
                   r.hillshade.uniform("u_sin_altitude")};
  r.buildAerProgram(1, false);
  r.face_id = gl::Program("mesh.vert.glsl", "face_id.frag.glsl");
  r.face_id_view_projection = r.face_id.uniform("u_view_projection");
}

Renderer::~Renderer() = default;

bool Renderer::hasMesh() const {
  return impl_->vao != 0;
}

void Renderer::uploadSmoothedNormals(const SmoothedNormals& normals) {
  Impl& r = *impl_;
  r.context.makeCurrent();
  if (r.vao == 0) throw std::logic_error("Renderer::uploadSmoothedNormals before upload");
  r.baselines.setSmoothedNormals(normals, r.vertex_count);
}

bool Renderer::hasSmoothedNormals() const {
  return impl_->baselines.hasSmoothedNormals();
}

std::string Renderer::description() const {
  impl_->context.makeCurrent();
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  return std::string(renderer ? renderer : "?") + ", " + (version ? version : "?");
}

// ------------------------------------------------------------------------------------------------
// [Renderer]
void Renderer::upload(const Bake& bake) {
  const Mesh& mesh = bake.mesh;
  const uint32_t faces = mesh.faceCount(), vertices = mesh.vertexCount();
  if (faces == 0) throw Error("cannot render an empty mesh");
  if (bake.vertex_normals.size() != size_t(3) * vertices) {
    throw std::invalid_argument(
        "bake is inconsistent: " + std::to_string(bake.vertex_normals.size() / 3) +
        " vertex normals for " + std::to_string(vertices) + " vertices");
  }
  if (bake.levelCount() > kMaxLevels) {
    throw Error("the renderer blends at most " + std::to_string(kMaxLevels) + " levels (bake has " +
                std::to_string(bake.levelCount()) + ")");
  }
  if (bake.weight_parts.level_count != bake.shading.size()) {
    throw std::invalid_argument("bake is inconsistent: weight parts of " +
                                std::to_string(bake.weight_parts.level_count) + " levels for " +
                                std::to_string(bake.shading.size()) + " shaded levels");
  }
  try {
    bake.weight_parts.validate(faces);
  } catch (const Error& e) {
    throw std::invalid_argument(std::string("bake is inconsistent: ") + e.what());
  }
  const bool per_vertex = bake.perVertex();
  const size_t values = per_vertex ? vertices : faces;
  for (const LevelShading& s : bake.shading) {
    if (s.value.size() != values) {
      throw std::invalid_argument("bake is inconsistent: a level has " +
                                  std::to_string(s.value.size()) + " shading values for " +
                                  std::to_string(values) + (per_vertex ? " vertices" : " faces"));
    }
  }
  for (uint32_t i : mesh.indices) {
    if (i >= vertices)
      throw std::invalid_argument("bake is inconsistent: vertex index out of range");
  }

  Impl& r = *impl_;
  r.context.makeCurrent();
  const uint32_t levels = bake.levelCount();
  const uint32_t words = std::max<uint32_t>(1, (levels + 3) / 4);  // attribute components

  // Per-face values (the paper style): one provoking vertex per face (see the top of this file).
  // Per-vertex values (the adaptive style): the mesh's own vertices carry them, so positions,
  // normals and indices go up as they are, without staging copies (a 10M-face bake's upload
  // would otherwise hold another 400 MB for a moment), and both draws share one index buffer.
  std::vector<uint32_t> indices;
  std::vector<uint32_t> source;    // output vertex -> input vertex
  std::vector<uint32_t> provokes;  // output vertex -> face it provokes
  if (!per_vertex) {
    indices = mesh.indices;
    source.resize(vertices);
    for (uint32_t v = 0; v < vertices; ++v) source[v] = v;
    provokes.assign(vertices, kInvalid);
  }
  for (uint32_t f = 0; f < faces && !per_vertex; ++f) {
    uint32_t* tri = &indices[3 * size_t(f)];
    int k = -1;
    for (int j = 2; j >= 0 && k < 0; --j)
      if (provokes[tri[j]] == kInvalid) k = j;  // prefer the current last vertex
    if (k < 0) {
      source.push_back(source[tri[2]]);
      provokes.push_back(kInvalid);
      tri[2] = static_cast<uint32_t>(source.size() - 1);
      k = 2;
    }
    if (k == 0) std::rotate(tri, tri + 1, tri + 3);  // (a, b, c) -> (b, c, a)
    if (k == 1) std::rotate(tri, tri + 2, tri + 3);  // (a, b, c) -> (c, a, b)
    provokes[tri[2]] = f;
  }
  const size_t out_vertices = per_vertex ? vertices : source.size();
  if (out_vertices > size_t(UINT32_MAX))
    throw Error("mesh too large to render (vertex ids overflow)");
  std::vector<float> positions, normals;
  if (!per_vertex) {
    positions = gatherVertices(mesh.positions, 3, source);
    normals = gatherVertices(bake.vertex_normals, 3, source);
  }
  const std::vector<float>& position_data = per_vertex ? mesh.positions : positions;
  const std::vector<float>& normal_data = per_vertex ? bake.vertex_normals : normals;
  std::vector<uint32_t> shading(words * out_vertices, 0u);
  for (size_t v = 0; v < out_vertices; ++v) {
    const uint32_t element = per_vertex ? uint32_t(v) : provokes[v];
    if (element == kInvalid) continue;
    for (uint32_t l = 0; l < levels; ++l) {
      shading[words * v + l / 4] |= uint32_t(bake.shading[l].value[element]) << (8 * (l % 4));
    }
  }

  r.buildAerProgram(words, per_vertex);
  r.releaseMesh();
  while (glGetError() != GL_NO_ERROR) {
  }
  glCreateBuffers(1, &r.positions);
  glNamedBufferStorage(r.positions, GLsizeiptr(position_data.size() * sizeof(float)),
                       position_data.data(), 0);
  glCreateBuffers(1, &r.normals);
  glNamedBufferStorage(r.normals, GLsizeiptr(normal_data.size() * sizeof(float)),
                       normal_data.data(), 0);
  glCreateBuffers(1, &r.indices);
  glNamedBufferStorage(r.indices, GLsizeiptr(mesh.indices.size() * sizeof(uint32_t)),
                       mesh.indices.data(), 0);
  // SPEC §8.4: the adaptive style's view light far away, on normals smoothed over about 1.6 mean
  // edges (attribute 3; aer.vert.glsl mixes them in where faces shrink below a pixel).
  const std::vector<float> smooth =
      per_vertex ? smoothVertexNormals(mesh, bake.vertex_normals, kViewLightSmoothingPasses)
                 : std::vector<float>();
  size_t plain_faces = 0;
  if (per_vertex) {
    // The faces without the view light's floor first (aer_plain), then those with it; one
    // buffer for both draws where all faces are of one kind.
    const std::vector<uint8_t> floor = viewFloorFaces(mesh, bake.vertex_normals, smooth);
    plain_faces = size_t(std::count(floor.begin(), floor.end(), uint8_t{0}));
    if (plain_faces == 0 || plain_faces == faces) {
      r.indices_aer = r.indices;
    } else {
      indices.resize(mesh.indices.size());
      gl::orderByViewFloor(mesh.indices.data(), floor.data(), 0, faces, indices.data());
      glCreateBuffers(1, &r.indices_aer);
      glNamedBufferStorage(r.indices_aer, GLsizeiptr(indices.size() * sizeof(uint32_t)),
                           indices.data(), 0);
      std::vector<uint32_t>().swap(indices);
    }
  } else {
    glCreateBuffers(1, &r.indices_aer);
    glNamedBufferStorage(r.indices_aer, GLsizeiptr(indices.size() * sizeof(uint32_t)),
                         indices.data(), 0);
  }
  glCreateBuffers(1, &r.shading);
  glNamedBufferStorage(r.shading, GLsizeiptr(shading.size() * sizeof(uint32_t)), shading.data(), 0);

  for (GLuint* vao : {&r.vao, &r.vao_aer}) {
    glCreateVertexArrays(1, vao);
    glVertexArrayVertexBuffer(*vao, 0, r.positions, 0, 3 * sizeof(float));
    glVertexArrayAttribFormat(*vao, 0, 3, GL_FLOAT, GL_FALSE, 0);
    glVertexArrayAttribBinding(*vao, 0, 0);
    glEnableVertexArrayAttrib(*vao, 0);
    glVertexArrayVertexBuffer(*vao, 1, r.normals, 0, 3 * sizeof(float));
    glVertexArrayAttribFormat(*vao, 1, 3, GL_FLOAT, GL_FALSE, 0);
    glVertexArrayAttribBinding(*vao, 1, 1);
    glEnableVertexArrayAttrib(*vao, 1);
  }
  glVertexArrayElementBuffer(r.vao, r.indices);
  // Integer attribute of `words` components, as aer.vert.glsl declares it for AER_WORDS = words.
  glVertexArrayVertexBuffer(r.vao_aer, 2, r.shading, 0, GLsizei(words * sizeof(uint32_t)));
  glVertexArrayAttribIFormat(r.vao_aer, 2, GLint(words), GL_UNSIGNED_INT, 0);
  glVertexArrayAttribBinding(r.vao_aer, 2, 2);
  glEnableVertexArrayAttrib(r.vao_aer, 2);
  glVertexArrayElementBuffer(r.vao_aer, r.indices_aer);
  if (per_vertex) {
    glCreateBuffers(1, &r.smooth_normals);
    glNamedBufferStorage(r.smooth_normals, GLsizeiptr(smooth.size() * sizeof(float)), smooth.data(),
                         0);
    glVertexArrayVertexBuffer(r.vao_aer, 3, r.smooth_normals, 0, 3 * sizeof(float));
    glVertexArrayAttribFormat(r.vao_aer, 3, 3, GL_FLOAT, GL_FALSE, 0);
    glVertexArrayAttribBinding(r.vao_aer, 3, 3);
    glEnableVertexArrayAttrib(r.vao_aer, 3);
  }
  if (glGetError() == GL_OUT_OF_MEMORY) {
    r.releaseMesh();
    throw Error("out of GPU memory uploading a mesh of " + std::to_string(faces) + " faces");
  }
  r.duplicated_vertices = static_cast<uint32_t>(out_vertices - vertices);
  r.index_count = GLsizei(mesh.indices.size());
  r.aer_plain_indices = GLsizei(3 * plain_faces);
  r.level_count = levels;
  r.modulation_mid = bake.params.adaptive.mid;
  r.tone_logit = toneLogitTable(bake.params.adaptive.floor, bake.params.adaptive.mid);
  r.up = bake.params.up;
  r.parts = bake.weight_parts;
  r.mean_face_area = bake.mean_face_area;
  r.sphere = bake.sphere;
  r.vertex_count = vertices;
  if (per_vertex) {
    r.albedo.upload(mesh, [&](std::span<const uint32_t> triangles) {
      return viewFloorFaces(mesh, bake.vertex_normals, smooth, triangles);
    });
  } else {
    r.albedo.upload(mesh);
  }
  if (r.albedo.present()) {
    // The split vertices for the methods that multiply in their own pass: each takes its mesh
    // vertex's normal, shading words and smoothed normal.
    r.buildColourPrograms();
    const std::vector<uint32_t>& split = r.albedo.source();
    const std::vector<float> normals_c = gatherVertices(bake.vertex_normals, 3, split);
    const std::vector<float> smooth_c =
        gatherVertices(smooth, 3, split);  // empty unless per vertex
    const std::vector<uint32_t> shading_c =
        per_vertex ? gatherVertices(shading, words, split) : std::vector<uint32_t>();
    glCreateVertexArrays(1, &r.vao_colour);
    const GLuint vao = r.vao_colour;
    glVertexArrayVertexBuffer(vao, 0, r.albedo.positionBuffer(), 0, 3 * sizeof(float));
    glVertexArrayAttribFormat(vao, 0, 3, GL_FLOAT, GL_FALSE, 0);
    glVertexArrayAttribBinding(vao, 0, 0);
    glEnableVertexArrayAttrib(vao, 0);
    glCreateBuffers(1, &r.colour_normals);
    glNamedBufferStorage(r.colour_normals, GLsizeiptr(normals_c.size() * sizeof(float)),
                         normals_c.data(), 0);
    glVertexArrayVertexBuffer(vao, 1, r.colour_normals, 0, 3 * sizeof(float));
    glVertexArrayAttribFormat(vao, 1, 3, GL_FLOAT, GL_FALSE, 0);
    glVertexArrayAttribBinding(vao, 1, 1);
    glEnableVertexArrayAttrib(vao, 1);
    if (per_vertex) {
      glCreateBuffers(1, &r.colour_shading);
      glNamedBufferStorage(r.colour_shading, GLsizeiptr(shading_c.size() * sizeof(uint32_t)),
                           shading_c.data(), 0);
      glVertexArrayVertexBuffer(vao, 2, r.colour_shading, 0, GLsizei(words * sizeof(uint32_t)));
      glVertexArrayAttribIFormat(vao, 2, GLint(words), GL_UNSIGNED_INT, 0);
      glVertexArrayAttribBinding(vao, 2, 2);
      glEnableVertexArrayAttrib(vao, 2);
      glCreateBuffers(1, &r.colour_smooth);
      glNamedBufferStorage(r.colour_smooth, GLsizeiptr(smooth_c.size() * sizeof(float)),
                           smooth_c.data(), 0);
      glVertexArrayVertexBuffer(vao, 3, r.colour_smooth, 0, 3 * sizeof(float));
      glVertexArrayAttribFormat(vao, 3, 3, GL_FLOAT, GL_FALSE, 0);
      glVertexArrayAttribBinding(vao, 3, 3);
      glEnableVertexArrayAttrib(vao, 3);
    }
    glVertexArrayVertexBuffer(vao, 5, r.albedo.colourBuffer(), 0, 4);
    glVertexArrayAttribFormat(vao, 5, 4, GL_UNSIGNED_BYTE, GL_TRUE, 0);
    glVertexArrayAttribBinding(vao, 5, 5);
    glEnableVertexArrayAttrib(vao, 5);
    if (r.albedo.uvBuffer() != 0) {
      glVertexArrayVertexBuffer(vao, 6, r.albedo.uvBuffer(), 0, 2 * sizeof(float));
      glVertexArrayAttribFormat(vao, 6, 2, GL_FLOAT, GL_FALSE, 0);
      glVertexArrayAttribBinding(vao, 6, 6);
      glEnableVertexArrayAttrib(vao, 6);
    }
    glVertexArrayElementBuffer(vao, r.albedo.indexBuffer());
    if (glGetError() == GL_OUT_OF_MEMORY) {
      r.releaseMesh();
      throw Error("out of GPU memory uploading the colours of a mesh of " + std::to_string(faces) +
                  " faces");
    }
  }
}

FrameWeights Renderer::Impl::drawInto(GLuint framebuffer, uint32_t viewport_w, uint32_t viewport_h,
                                      const Camera& camera, const RenderParams& params) {
  if (vao == 0) throw std::logic_error("Renderer::draw before upload");
  if (params.width == 0 || params.height == 0) throw Error("render size must be at least 1x1");
  FrameWeights weights = params.frame
                             ? *params.frame
                             : computeFrameWeights(parts, mean_face_area, sphere, camera,
                                                   params.width, params.height, params.weights);
  const glm::mat4 view_projection =
      camera.projection(float(params.width) / float(params.height)) * camera.view();
  const glm::vec4 eye = camera.eyeHomogeneous();

  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
  glViewport(0, 0, GLsizei(viewport_w), GLsizei(viewport_h));
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glDisable(GL_DITHER);  // same bytes on every driver that honours it
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glProvokingVertex(GL_LAST_VERTEX_CONVENTION);  // aer.vert.glsl's per-face data
  const float clear[4] = {params.background.r, params.background.g, params.background.b, 1.0f};
  glClearNamedFramebufferfv(framebuffer, GL_COLOR, 0, clear);
  const float depth_one = 1.0f;
  glClearNamedFramebufferfv(framebuffer, GL_DEPTH, 0, &depth_one);

  // SPEC §11: every method draws grey (times params.albedo); the mesh's own colours multiply it
  // afterwards, in one pass for all of them.
  const bool colour = params.colour && albedo.present();
  // Lambert, the hillshades and the adaptive style's aer multiply in their own pass.
  const bool single = colour && vao_colour != 0 &&
                      (params.method == Method::kLambert || params.method == Method::kHillshade ||
                       params.method == Method::kHillshadeMulti ||
                       (params.method == Method::kAer && aer_per_vertex));
  if (params.method == Method::kExaggerated || params.method == Method::kRadianceScaling) {
    const gl::MeshDraw mesh{vao, index_count, vertex_count, sphere};
    if (params.method == Method::kExaggerated) {
      baselines.drawExaggerated(mesh, camera, view_projection, params);
      if (colour) albedo.draw(view_projection, false);
    } else {
      const uint32_t step = std::max<uint32_t>(1, viewport_w / params.width);  // the ssaa factor
      baselines.drawRadianceScaling(framebuffer, viewport_w, viewport_h, mesh, camera,
                                    view_projection, params, step);
      if (colour) {
        // Its last pass is a full-screen one: the frame's depth holds nothing of the mesh.
        glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
        glViewport(0, 0, GLsizei(viewport_w), GLsizei(viewport_h));
        glClearNamedFramebufferfv(framebuffer, GL_DEPTH, 0, &depth_one);
        albedo.draw(view_projection, true);
      }
    }
    return weights;
  }
  if (params.method == Method::kHillshade || params.method == Method::kHillshadeMulti) {
    const GroundFrame frame = groundFrame(up);
    const bool multi = params.method == Method::kHillshadeMulti;
    const float altitude = params.hillshade.altitude_deg;
    std::array<glm::vec3, 4> lights{};
    if (multi) {
      for (size_t k = 0; k < lights.size(); ++k)
        lights[k] = hillshadeLight(frame, kMultiHillshadeAzimuths[k], altitude);
    } else {
      lights[0] = hillshadeLight(frame, params.hillshade.azimuth_deg, altitude);
    }
    const HillshadeUniforms& u = single ? hillshade_cu : hillshade_u;
    glUseProgram(single ? hillshade_c.id() : hillshade.id());
    glUniformMatrix4fv(u.view_projection, 1, GL_FALSE, glm::value_ptr(view_projection));
    glUniform3fv(u.albedo, 1, glm::value_ptr(params.albedo));
    glUniform1i(u.multi, multi ? 1 : 0);
    glUniform3fv(u.light, 4, glm::value_ptr(lights[0]));
    glUniform3fv(u.east, 1, glm::value_ptr(frame.east));
    glUniform3fv(u.north, 1, glm::value_ptr(frame.north));
    glUniform1f(u.sin_altitude, std::sin(glm::radians(altitude)));
  } else if (params.method == Method::kLambert) {
    const LambertUniforms& u = single ? lambert_cu : lambert_u;
    glUseProgram(single ? lambert_c.id() : lambert.id());
    glUniformMatrix4fv(u.view_projection, 1, GL_FALSE, glm::value_ptr(view_projection));
    glUniform4fv(u.eye, 1, glm::value_ptr(eye));
    glUniform3fv(u.albedo, 1, glm::value_ptr(params.albedo));
  } else {
    std::array<float, kMaxLevels> blend{};
    float view_blend = weights.view_blend;
    if (params.solo_level >= 0) {
      if (uint32_t(params.solo_level) >= level_count)
        throw Error("level " + std::to_string(params.solo_level + 1) +
                    " does not exist (the bake has " + std::to_string(level_count) + ")");
      blend[size_t(params.solo_level)] = 1.0f;
      view_blend = 0.0f;
    } else {
      for (uint32_t l = 0; l < level_count && l < weights.level_blend.size(); ++l)
        blend[l] = weights.level_blend[l];
    }
    // SPEC §8.4 (adaptive): the levels modulate the view light, each relative to its value on
    // the reference surface, so their blend factors come divided by it.
    // With gains (SPEC §9) the levels' logits are taken about mid in the vertex stage instead.
    const bool gains = weights.gains && params.solo_level < 0;  // a level alone: as before
    if (aer_per_vertex && !gains) {
      for (float& b : blend) b /= modulation_mid;
    }
    buildAerProgram(aer_words, aer_per_vertex, gains, single);
    // Both programs of the adaptive style take the same uniforms; the floor's last.
    for (int k = aer_per_vertex ? 0 : 1; k < 2; ++k) {
      const AerUniforms& u = k == 0 ? aer_plain_u : aer_u;
      glUseProgram(k == 0 ? aer_plain.id() : aer.id());
      glUniformMatrix4fv(u.view_projection, 1, GL_FALSE, glm::value_ptr(view_projection));
      glUniform4fv(u.eye, 1, glm::value_ptr(eye));
      glUniform3fv(u.albedo, 1, glm::value_ptr(params.albedo));
      glUniform4fv(u.level_blend, kMaxLevels / 4, blend.data());  // u_level_blend[2]
      glUniform1f(u.view_blend, view_blend);
      if (aer_per_vertex) {
        // Where a face spans the view normal's mix target (kViewNormalMixTarget times the view
        // light's): its depth (perspective), or for an orthographic camera, where depth does not
        // matter, the face's size over the target.
        const float target = weights.view_mix_px;
        const float face_world = 2.0f * std::sqrt(mean_face_area / 3.14159265f);
        const float face_scale = face_world * camera.focalPixels(float(params.height)) / target;
        const glm::vec3 fwd = camera.forward();
        const glm::vec4 axis = camera.orthographic()
                                   ? glm::vec4(0.0f, 0.0f, 0.0f, 1.0f)
                                   : glm::vec4(fwd, -glm::dot(camera.pose.eye, fwd));
        glUniform4fv(u.depth_axis, 1, glm::value_ptr(axis));
        glUniform1f(u.face_depth, face_scale);
        if (gains) {
          glUniform1fv(u.logit, GLsizei(tone_logit.size()), tone_logit.data());
          glUniform1f(u.bound, weights.bound);
          glUniform1f(u.exposure, weights.exposure);
          glUniform1f(u.bright_share, weights.bright_share);
        }
      }
    }
  }
  if (single) {
    // The sampler u_texture keeps its default, unit 0, where drawGroups binds each texture.
    const GLint textured = params.method == Method::kLambert ? lambert_cu.textured
                           : params.method == Method::kAer   ? aer_u.textured
                                                             : hillshade_cu.textured;
    glBindVertexArray(vao_colour);
    if (params.method == Method::kAer)
      albedo.drawGroups({aer_plain.id(), aer_plain_u.textured}, {aer.id(), aer_u.textured});
    else
      albedo.drawGroups(textured);
  } else if (params.method == Method::kAer && aer_per_vertex) {
    glBindVertexArray(vao_aer);
    if (aer_plain_indices > 0) {
      glUseProgram(aer_plain.id());
      gl::drawTriangles(size_t(aer_plain_indices));
    }
    if (aer_plain_indices < index_count) {
      glUseProgram(aer.id());
      gl::drawTriangles(size_t(index_count - aer_plain_indices), size_t(aer_plain_indices));
    }
  } else {
    glBindVertexArray(params.method == Method::kAer ? vao_aer : vao);
    gl::drawTriangles(index_count);
  }
  glBindVertexArray(0);
  glUseProgram(0);
  if (colour && !single) albedo.draw(view_projection, false);
  return weights;
}

FrameWeights Renderer::draw(const Camera& camera, const RenderParams& params) {
  Impl& r = *impl_;
  r.context.makeCurrent();
  const uint32_t ssaa = std::max<uint32_t>(1, params.ssaa);
  if (params.width == 0 || params.height == 0) throw Error("render size must be at least 1x1");
  r.color_target.ensure(params.width * ssaa, params.height * ssaa);
  FrameWeights weights = r.drawInto(r.color_target.framebuffer, params.width * ssaa,
                                    params.height * ssaa, camera, params);
  r.last_width = params.width;
  r.last_height = params.height;
  r.last_ssaa = ssaa;
  return weights;
}

FrameWeights Renderer::drawTo(uint32_t framebuffer, const Camera& camera,
                              const RenderParams& params) {
  impl_->context.makeCurrent();
  return impl_->drawInto(framebuffer, params.width, params.height, camera, params);
}

void Renderer::finish() {
  impl_->context.makeCurrent();
  glFinish();
}

Image Renderer::readImage() {
  Impl& r = *impl_;
  r.context.makeCurrent();
  if (r.color_target.framebuffer == 0 || r.last_width == 0)
    throw std::logic_error("readImage before draw");
  Image big;
  big.width = r.color_target.width;
  big.height = r.color_target.height;
  std::vector<uint8_t> rows(size_t(4) * big.width * big.height);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glNamedFramebufferReadBuffer(r.color_target.framebuffer, GL_COLOR_ATTACHMENT0);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, r.color_target.framebuffer);
  glReadPixels(0, 0, GLsizei(big.width), GLsizei(big.height), GL_RGBA, GL_UNSIGNED_BYTE,
               rows.data());
  glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  // GL's rows are bottom first; images are top first.
  big.rgba.resize(rows.size());
  const size_t stride = size_t(4) * big.width;
  for (uint32_t y = 0; y < big.height; ++y) {
    std::memcpy(big.rgba.data() + size_t(y) * stride,
                rows.data() + size_t(big.height - 1 - y) * stride, stride);
  }
  return downsampleBox(big, r.last_ssaa);
}

Image Renderer::render(const Camera& camera, const RenderParams& params, FrameWeights* weights) {
  FrameWeights w = draw(camera, params);
  if (weights != nullptr) *weights = std::move(w);
  return readImage();
}

std::vector<uint32_t> Renderer::renderFaceIds(const Camera& camera, uint32_t width,
                                              uint32_t height) {
  Impl& r = *impl_;
  r.context.makeCurrent();
  if (r.vao == 0) throw std::logic_error("Renderer::renderFaceIds before upload");
  r.id_target.ensure(width, height);
  const glm::mat4 view_projection = camera.projection(float(width) / float(height)) * camera.view();
  const GLuint fb = r.id_target.framebuffer;
  glBindFramebuffer(GL_FRAMEBUFFER, fb);
  glViewport(0, 0, GLsizei(width), GLsizei(height));
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  const GLuint zero[4] = {0, 0, 0, 0};
  glClearNamedFramebufferuiv(fb, GL_COLOR, 0, zero);
  const float depth_one = 1.0f;
  glClearNamedFramebufferfv(fb, GL_DEPTH, 0, &depth_one);
  glUseProgram(r.face_id.id());
  glUniformMatrix4fv(r.face_id_view_projection, 1, GL_FALSE, glm::value_ptr(view_projection));
  glBindVertexArray(r.vao);
  // One call: face_id.frag.glsl / face_color.frag.glsl read gl_PrimitiveID as the face id, and
  // drawTriangles' pieces would each start it at 0.
  glDrawElements(GL_TRIANGLES, r.index_count, GL_UNSIGNED_INT, nullptr);
  glBindVertexArray(0);
  glUseProgram(0);

  std::vector<uint32_t> rows(size_t(width) * height);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glNamedFramebufferReadBuffer(fb, GL_COLOR_ATTACHMENT0);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fb);
  glReadPixels(0, 0, GLsizei(width), GLsizei(height), GL_RED_INTEGER, GL_UNSIGNED_INT, rows.data());
  glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  std::vector<uint32_t> ids(rows.size());
  for (uint32_t y = 0; y < height; ++y) {
    std::memcpy(ids.data() + size_t(y) * width, rows.data() + size_t(height - 1 - y) * width,
                size_t(width) * 4);
  }
  return ids;
}

// ------------------------------------------------------------------------------------------------
// [Face colours] Debug views for the viewer; the Bake's own index buffer, so gl_PrimitiveID is the
// face id (as in the ID pass). The colours live in a storage buffer read per fragment: slower than
// method aer's per-vertex layout, which does not matter for a debug view.
void Renderer::setFaceColors(const std::vector<uint32_t>& rgba) {
  Impl& r = *impl_;
  r.context.makeCurrent();
  if (r.vao == 0) throw std::logic_error("Renderer::setFaceColors before upload");
  const size_t faces = size_t(r.index_count) / 3;
  if (rgba.size() != faces) {
    throw std::invalid_argument("face colours: " + std::to_string(rgba.size()) + " colours for " +
                                std::to_string(faces) + " faces");
  }
  if (r.face_color.id() == 0) {
    r.face_color = gl::Program("mesh.vert.glsl", "face_color.frag.glsl");
    r.face_color_u[0] = r.face_color.uniform("u_view_projection");
    r.face_color_u[1] = r.face_color.uniform("u_eye");
    r.face_color_u[2] = r.face_color.uniform("u_albedo");
    r.face_color_u[3] = r.face_color.uniform("u_shade_mix");
  }
  if (r.face_colors != 0) glDeleteBuffers(1, &r.face_colors);
  r.face_colors = 0;
  while (glGetError() != GL_NO_ERROR) {
  }
  glCreateBuffers(1, &r.face_colors);
  glNamedBufferStorage(r.face_colors, GLsizeiptr(rgba.size() * sizeof(uint32_t)), rgba.data(), 0);
  if (glGetError() == GL_OUT_OF_MEMORY) {
    glDeleteBuffers(1, &r.face_colors);
    r.face_colors = 0;
    throw Error("out of GPU memory for the face colours of " + std::to_string(faces) + " faces");
  }
}

FrameWeights Renderer::drawFaceColorsTo(uint32_t framebuffer, const Camera& camera,
                                        const RenderParams& params, float shade_mix) {
  Impl& r = *impl_;
  r.context.makeCurrent();
  if (r.vao == 0 || r.face_colors == 0)
    throw std::logic_error("Renderer::drawFaceColorsTo before setFaceColors");
  if (params.width == 0 || params.height == 0) throw Error("render size must be at least 1x1");
  FrameWeights weights = computeFrameWeights(r.parts, r.mean_face_area, r.sphere, camera,
                                             params.width, params.height, params.weights);
  const glm::mat4 view_projection =
      camera.projection(float(params.width) / float(params.height)) * camera.view();
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
  glViewport(0, 0, GLsizei(params.width), GLsizei(params.height));
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glDisable(GL_DITHER);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  const float clear[4] = {params.background.r, params.background.g, params.background.b, 1.0f};
  glClearNamedFramebufferfv(framebuffer, GL_COLOR, 0, clear);
  const float depth_one = 1.0f;
  glClearNamedFramebufferfv(framebuffer, GL_DEPTH, 0, &depth_one);
  glUseProgram(r.face_color.id());
  glUniformMatrix4fv(r.face_color_u[0], 1, GL_FALSE, glm::value_ptr(view_projection));
  glUniform4fv(r.face_color_u[1], 1, glm::value_ptr(camera.eyeHomogeneous()));
  glUniform3fv(r.face_color_u[2], 1, glm::value_ptr(params.albedo));
  glUniform1f(r.face_color_u[3], std::clamp(shade_mix, 0.0f, 1.0f));
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, r.face_colors);
  glBindVertexArray(r.vao);
  // One call: face_id.frag.glsl / face_color.frag.glsl read gl_PrimitiveID as the face id, and
  // drawTriangles' pieces would each start it at 0.
  glDrawElements(GL_TRIANGLES, r.index_count, GL_UNSIGNED_INT, nullptr);
  glBindVertexArray(0);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, 0);
  glUseProgram(0);
  return weights;
}

}  // namespace aer
