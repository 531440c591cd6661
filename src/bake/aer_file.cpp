// The .aer file: a Bake as little-endian bytes (docs/file-format.md is the byte layout).
//
//   header   magic "AERBAKE\0", u32 format version, u64 file size (all bytes, checksum included)
//   sections PARM SRCH MESH VNRM SHAD SUMM PART GEOM (and GEOR in version 8, a DEM's bake, or APPR
//            in version 9, a bake with the mesh's colours), in this order, each a 4-byte tag, a u64
//            payload length and the payload
//   trailer  u64 checksum of every byte before it: XXH3-64 (seed 0) from version 7, FNV-1a 64
//            before (aerChecksum)
//
// The reader checks, in this order: magic ("not an aer file"), version, declared size against the
// real one ("truncated"), checksum ("corrupted (checksum mismatch)"), then parses every section
// with a bounds check before each read: no count is trusted before the bytes it needs are known to
// be there, so even a file crafted with a valid checksum cannot make it read out of bounds.
#include <zlib.h>
// Header-only (inlined here): no library to link or to ship beside the binaries.
#define XXH_INLINE_ALL
#include <xxhash.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "../common/mapped_file.hpp"
#include "aer/bake.hpp"
#include "aer/error.hpp"
#include "aer/io.hpp"

namespace aer {

namespace {

constexpr char kMagic[8] = {'A', 'E', 'R', 'B', 'A', 'K', 'E', '\0'};
constexpr size_t kHeaderBytes = 8 + 4 + 8;
constexpr size_t kTrailerBytes = 8;

// ---------------------------------------------------------------------------------------------
// Writing.

// Where a Writer's bytes go: counted only (the first of the two passes, which learns every
// section's length), or handed on in order with their checksum running (the version's:
// aerChecksum). Large arrays go on as they are (no copy); small values gather in a buffer first.
class Sink {
 public:
  using Out = std::function<void(const void*, size_t)>;
  Sink() = default;  // counts only
  Sink(Out out, uint32_t version) : out_(std::move(out)), xxh3_(version > kAerFormatVersionFnv) {
    buffer_.reserve(kBuffer);
    XXH3_64bits_reset(&state_);
  }
  bool counting() const { return !out_; }
  uint64_t size() const { return size_; }
  uint64_t hash() const { return xxh3_ ? XXH3_64bits_digest(&state_) : hash_; }
  void put(const void* data, size_t n) {
    if (!counting()) hash(data, n);
    putUnhashed(data, n);
  }
  // Bytes past the checksum (the trailer).
  void putUnhashed(const void* data, size_t n) {
    size_ += n;
    if (counting()) return;
    const uint8_t* p = static_cast<const uint8_t*>(data);
    if (n >= kBuffer) {
      flush();
      out_(p, n);
    } else {
      if (buffer_.size() + n > kBuffer) flush();
      buffer_.insert(buffer_.end(), p, p + n);
    }
  }
  void flush() {
    if (!buffer_.empty()) out_(buffer_.data(), buffer_.size());
    buffer_.clear();
  }

 private:
  void hash(const void* data, size_t n) {
    if (xxh3_)
      XXH3_64bits_update(&state_, data, n);
    else
      hash_ = fnv1a64(data, n, hash_);
  }
  static constexpr size_t kBuffer = size_t{1} << 20;
  Out out_;
  std::vector<uint8_t> buffer_;
  uint64_t size_ = 0;
  bool xxh3_ = false;
  XXH3_state_t state_;
  uint64_t hash_ = 0xcbf29ce484222325ull;
};

// The file's values, little-endian, into a Sink. Sections: tag, u64 payload length, payload; the
// lengths come from a counting pass over the same bake (lengths()), so that nothing written is
// patched afterwards and the checksum can run as the bytes go.
class Writer {
 public:
  Writer(Sink& sink, std::vector<uint64_t> lengths = {})
      : sink_(sink), lengths_(std::move(lengths)) {}
  void u8(uint8_t v) { sink_.put(&v, 1); }
  void u32(uint32_t v) {
    uint8_t b[4];
    for (int i = 0; i < 4; ++i) b[i] = static_cast<uint8_t>(v >> (8 * i));
    sink_.put(b, 4);
  }
  void u64(uint64_t v) {
    uint8_t b[8];
    for (int i = 0; i < 8; ++i) b[i] = static_cast<uint8_t>(v >> (8 * i));
    sink_.put(b, 8);
  }
  void f32(float v) { u32(std::bit_cast<uint32_t>(v)); }
  void f64(double v) { u64(std::bit_cast<uint64_t>(v)); }
  void bytes(const void* data, size_t n) { sink_.put(data, n); }
  // Arrays of 4-byte scalars: as they are on a little-endian host, byte by byte otherwise.
  template <typename T>
  void array32(const std::vector<T>& v) {
    static_assert(sizeof(T) == 4);
    if constexpr (std::endian::native == std::endian::little) {
      bytes(v.data(), 4 * v.size());
    } else {
      for (T x : v) u32(std::bit_cast<uint32_t>(x));
    }
  }
  void vec3(glm::vec3 v) {
    f32(v.x);
    f32(v.y);
    f32(v.z);
  }

  // Sections: tag, then the payload's length (counted: 0 now, learnt at end()).
  void begin(const char (&tag)[5]) {
    bytes(tag, 4);
    if (sink_.counting()) {
      u64(0);
      start_ = sink_.size();
    } else {
      u64(lengths_.at(section_++));
    }
  }
  void end() {
    if (sink_.counting()) lengths_.push_back(sink_.size() - start_);
  }
  const std::vector<uint64_t>& lengths() const { return lengths_; }

 private:
  Sink& sink_;
  std::vector<uint64_t> lengths_;
  size_t section_ = 0;
  uint64_t start_ = 0;
};

// ---------------------------------------------------------------------------------------------
// Reading. Every read checks the bytes are there; a failure after the checksum has passed can only
// come from a file written wrongly or crafted, so it is reported as "corrupted (...)".

class Reader {
 public:
  Reader(const uint8_t* data, size_t size, const std::string& name)
      : p_(data), end_(data + size), name_(name) {}

  [[noreturn]] void fail(const std::string& why) const { throw Error(name_ + ": " + why); }
  [[noreturn]] void corrupt(const std::string& what) const { fail("corrupted (" + what + ")"); }

  size_t remaining() const { return static_cast<size_t>(end_ - p_); }
  void need(size_t n, const char* what) const {
    if (n > remaining()) corrupt(std::string(what) + " runs past its section");
  }
  uint8_t u8(const char* what) {
    need(1, what);
    return *p_++;
  }
  uint32_t u32(const char* what) {
    need(4, what);
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(p_[i]) << (8 * i);
    p_ += 4;
    return v;
  }
  uint64_t u64(const char* what) {
    need(8, what);
    uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(p_[i]) << (8 * i);
    p_ += 8;
    return v;
  }
  float f32(const char* what) { return std::bit_cast<float>(u32(what)); }
  double f64(const char* what) { return std::bit_cast<double>(u64(what)); }
  std::string text(const char* what) {
    const uint32_t n = u32(what);
    need(n, what);
    std::string s(reinterpret_cast<const char*>(p_), n);
    p_ += n;
    return s;
  }
  glm::vec3 vec3(const char* what) {
    const float x = f32(what), y = f32(what), z = f32(what);
    return {x, y, z};
  }
  // count elements of 4 bytes; the size check divides, so count * 4 cannot overflow.
  template <typename T>
  void array32(std::vector<T>& out, uint64_t count, const char* what) {
    static_assert(sizeof(T) == 4);
    if (count > remaining() / 4) corrupt(std::string(what) + " runs past its section");
    out.resize(static_cast<size_t>(count));
    if constexpr (std::endian::native == std::endian::little) {
      if (count > 0) std::memcpy(out.data(), p_, 4 * static_cast<size_t>(count));
      p_ += 4 * count;
    } else {
      for (auto& x : out) x = std::bit_cast<T>(u32(what));
    }
  }
  void array8(std::vector<uint8_t>& out, uint64_t count, const char* what) {
    if (count > remaining()) corrupt(std::string(what) + " runs past its section");
    out.assign(p_, p_ + count);
    p_ += count;
  }

  // The next section must carry this tag; returns a reader bounded to its payload.
  Reader section(const char (&tag)[5]) {
    if (remaining() < 12) corrupt(std::string("section ") + tag + " is missing");
    if (std::memcmp(p_, tag, 4) != 0) corrupt(std::string("expected section ") + tag);
    p_ += 4;
    const uint64_t length = u64("section length");
    if (length > remaining()) corrupt(std::string("section ") + tag + " runs past the file");
    Reader sub(p_, static_cast<size_t>(length), name_);
    sub.tag_ = tag;
    p_ += length;
    return sub;
  }
  // A section must be consumed exactly.
  void finish() const {
    if (remaining() != 0)
      corrupt("section " + tag_ + " has " + std::to_string(remaining()) + " unexpected bytes");
  }

 private:
  const uint8_t* p_;
  const uint8_t* end_;
  const std::string& name_;
  std::string tag_;
};

// Version 3 (the paper style's layout): the paper's parameters. Version 4 puts the style first
// and the adaptive style's parameters after them; version 5 adds the up axis at the end.
void writeParams(Writer& w, const BakeParams& p, uint32_t version) {
  if (version >= 4) w.u8(static_cast<uint8_t>(p.style));
  w.f32(p.hierarchy.base_angle_deg);
  w.f32(p.hierarchy.level_angle_deg);
  w.f32(p.hierarchy.dominant_fraction);
  w.f32(p.hierarchy.smooth_angle_deg);
  w.u32(p.hierarchy.levels);
  w.u64(p.hierarchy.seed);
  w.f32(p.zenith_deg);
  w.vec3(p.key_light);
  w.u8(p.cast_shadows ? 1 : 0);
  w.u8(static_cast<uint8_t>(p.smooth_rule));
  if (version < 4) return;
  w.u8(static_cast<uint8_t>(p.hierarchy.rule));
  w.u32(p.hierarchy.span_base_faces);
  w.u32(p.hierarchy.span_top_patches);
  w.f32(p.adaptive.floor);
  w.f32(p.adaptive.mid);
  w.f32(p.adaptive.contrast);
  w.f32(p.adaptive.contrast_top);
  w.f32(p.adaptive.gain_max);
  w.u32(p.adaptive.detail_lag);
  if (version < 5) return;
  w.vec3(p.up);
}

BakeParams readParams(Reader& r, uint32_t version) {
  BakeParams p = defaultBakeParams(Style::kPaper);
  if (version >= 4) {
    const uint8_t style = r.u8("style");
    if (style > static_cast<uint8_t>(Style::kAdaptive))
      r.corrupt("style is " + std::to_string(style));
    p.style = static_cast<Style>(style);
  }
  p.hierarchy.base_angle_deg = r.f32("base angle");
  p.hierarchy.level_angle_deg = r.f32("level angle");
  p.hierarchy.dominant_fraction = r.f32("dominant fraction");
  p.hierarchy.smooth_angle_deg = r.f32("smooth angle");
  p.hierarchy.levels = r.u32("levels");
  p.hierarchy.seed = r.u64("seed");
  p.zenith_deg = r.f32("zenith");
  p.key_light = r.vec3("key light");
  const uint8_t cast = r.u8("cast shadows");
  if (cast > 1) r.corrupt("cast shadows flag is " + std::to_string(cast));
  p.cast_shadows = cast == 1;
  const uint8_t rule = r.u8("smooth rule");
  if (rule > static_cast<uint8_t>(SmoothRule::kOff))
    r.corrupt("smooth rule is " + std::to_string(rule));
  p.smooth_rule = static_cast<SmoothRule>(rule);
  if (version >= 4) {
    const uint8_t level_rule = r.u8("level rule");
    if (level_rule > static_cast<uint8_t>(LevelRule::kSpan))
      r.corrupt("level rule is " + std::to_string(level_rule));
    p.hierarchy.rule = static_cast<LevelRule>(level_rule);
    p.hierarchy.span_base_faces = r.u32("span base faces");
    p.hierarchy.span_top_patches = r.u32("span top patches");
    p.adaptive.floor = r.f32("adaptive floor");
    p.adaptive.mid = r.f32("adaptive mid");
    p.adaptive.contrast = r.f32("adaptive contrast");
    p.adaptive.contrast_top = r.f32("adaptive top contrast");
    p.adaptive.gain_max = r.f32("adaptive gain limit");
    p.adaptive.detail_lag = r.u32("adaptive detail lag");
  }
  if (version >= 5) p.up = r.vec3("up axis");
  // The same ranges as a bake accepts (cast shadows aside: a build with them may write the flag).
  BakeParams check = p;
  check.cast_shadows = false;
  try {
    validateBakeParams(check);
  } catch (const Error& e) {
    r.corrupt(e.what());
  }
  return p;
}

bool allFinite(const std::vector<float>& v) {
  for (float x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

// Version 6's SHAD values: each level's values as the differences of consecutive values (mod
// 256, the first from 0), deflated (zlib format, level 1), one stream a level, so that the levels
// pack and unpack on all threads. Neighbouring vertices (or faces) mostly come one after another
// in a mesh's order and their values are close, so the differences are mostly small: the 2M
// terrain's 8 levels take 1.1 bytes a face instead of 4.0 (deflate's level 6 would take 0.8, at
// 4.5x the time). Returned as written: per level, u64 length and the stream.
constexpr uint8_t kShadingRaw = 0, kShadingDeflate = 1;

std::vector<uint8_t> packShading(const Bake& bake) {
  const int levels = static_cast<int>(bake.levelCount());
  std::vector<std::vector<uint8_t>> streams(levels);
  bool failed = false;
#pragma omp parallel for schedule(dynamic, 1) reduction(|| : failed)
  for (int l = 0; l < levels; ++l) {
    const std::vector<uint8_t>& value = bake.shading[size_t(l)].value;
    std::vector<uint8_t> deltas(value.size());
    uint8_t previous = 0;
    for (size_t i = 0; i < value.size(); ++i) {
      deltas[i] = static_cast<uint8_t>(value[i] - previous);
      previous = value[i];
    }
    uLongf size = compressBound(static_cast<uLong>(deltas.size()));
    std::vector<uint8_t>& stream = streams[size_t(l)];
    stream.resize(size);
    failed = failed || compress2(stream.data(), &size, deltas.data(),
                                 static_cast<uLong>(deltas.size()), 1) != Z_OK;
    stream.resize(size);
  }
  if (failed) throw Error("cannot compress the shading values");
  std::vector<uint8_t> packed;
  for (const std::vector<uint8_t>& stream : streams) {
    for (int i = 0; i < 8; ++i)
      packed.push_back(static_cast<uint8_t>(uint64_t{stream.size()} >> (8 * i)));
    packed.insert(packed.end(), stream.begin(), stream.end());
  }
  return packed;
}

}  // namespace

uint64_t aerChecksum(uint32_t version, const void* data, size_t size) {
  // FNV-1a a byte at a time ran at 0.8 GB/s, a third of a second on a 10M-face bake's 262 MB
  // file, written or read; XXH3 at some 15 GB/s.
  return version > kAerFormatVersionFnv ? XXH3_64bits(data, size) : fnv1a64(data, size);
}

uint32_t aerFormatVersion(const Bake& bake) {
  // A paper bake about aer's own up keeps the layout it has always had (version 3), byte for byte.
  const bool plain_paper =
      bake.params.style == Style::kPaper && bake.params.up == glm::vec3(0, 0, 1);
  if (bake.from_dem) return kAerFormatVersionGeo;
  if (!bake.mesh.appearance.empty()) return kAerFormatVersionAppearance;
  return plain_paper ? kAerFormatVersionPaper : kAerFormatVersion;
}

namespace {

// The file's bytes but the trailer, into w; file_size: the whole file's (0 while counting);
// packed: packShading(bake) for versions 6 and 7.
void writeBake(Writer& w, const Bake& bake, uint64_t file_size,
               const std::vector<uint8_t>& packed) {
  const Mesh& mesh = bake.mesh;
  const uint32_t vertex_count = mesh.vertexCount();
  const uint32_t face_count = mesh.faceCount();
  const uint32_t version = aerFormatVersion(bake);
  w.bytes(kMagic, sizeof kMagic);
  w.u32(version);
  w.u64(file_size);

  w.begin("PARM");
  writeParams(w, bake.params, version);
  w.end();

  w.begin("SRCH");
  w.u64(bake.source_hash);
  w.end();

  w.begin("MESH");
  w.u32(vertex_count);
  w.u32(face_count);
  const bool features = !mesh.face_feature.empty();
  w.u8(features ? 1 : 0);
  w.array32(mesh.positions);
  w.array32(mesh.indices);
  if (features) w.bytes(mesh.face_feature.data(), mesh.face_feature.size());
  w.end();

  w.begin("VNRM");
  w.array32(bake.vertex_normals);
  w.end();

  w.begin("SHAD");
  w.u32(bake.levelCount());
  if (version >= 6) {
    for (const LevelShading& s : bake.shading) {
      w.f32(s.exposure);
      w.f32(s.shadow_fraction);
    }
    w.u8(kShadingDeflate);
    w.bytes(packed.data(), packed.size());
  } else {
    for (const LevelShading& s : bake.shading) {
      w.f32(s.exposure);
      w.f32(s.shadow_fraction);
      w.bytes(s.value.data(), s.value.size());  // faces (paper) or vertices (adaptive)
    }
  }
  w.end();

  w.begin("SUMM");
  w.u32(static_cast<uint32_t>(bake.summary.size()));
  for (const LevelSummary& s : bake.summary) {
    w.u32(s.patch_count);
    w.u32(s.dominant_min);
    w.u32(s.dominant_max);
    w.u32(s.dominant_count);
  }
  w.end();

  const WeightParts& parts = bake.weight_parts;
  w.begin("PART");
  w.u32(parts.partCount());
  w.u32(parts.level_count);
  if (version >= 4) w.u8(parts.magnificationForm() ? 1 : 0);
  w.array32(parts.centroid);
  w.array32(parts.vector_area);
  w.array32(parts.face_count);
  if (parts.magnificationForm()) {
    w.array32(parts.area);
    w.array32(parts.level_area);
  } else {
    w.array32(parts.dominant_count);
    w.array32(parts.level_patch);
  }
  w.end();

  w.begin("GEOM");
  w.vec3(bake.sphere.center);
  w.f32(bake.sphere.radius);
  w.f32(bake.mean_face_area);
  w.end();

  if (version == kAerFormatVersionAppearance) {
    // SPEC §11: flags (1 colours, 2 textured), corner colours, corner UVs, face textures (u16),
    // then the textures: name, size, wrap modes, mime and encoded bytes, or raw RGBA when the
    // model's image was of another format (mime "").
    const Appearance& a = mesh.appearance;
    w.begin("APPR");
    w.u8(static_cast<uint8_t>((a.corner_colors.empty() ? 0 : 1) | (a.textured() ? 2 : 0)));
    if (!a.corner_colors.empty()) w.bytes(a.corner_colors.data(), a.corner_colors.size());
    if (a.textured()) {
      w.array32(a.corner_uvs);
      for (uint16_t t : a.face_texture) {
        const uint8_t le[2] = {uint8_t(t & 255), uint8_t(t >> 8)};
        w.bytes(le, 2);
      }
      w.u32(static_cast<uint32_t>(a.textures.size()));
      for (const Texture& t : a.textures) {
        w.u32(static_cast<uint32_t>(t.name.size()));
        w.bytes(t.name.data(), t.name.size());
        w.u32(t.width);
        w.u32(t.height);
        w.u8(static_cast<uint8_t>(t.wrap_s));
        w.u8(static_cast<uint8_t>(t.wrap_t));
        const bool encoded = !t.encoded.empty();
        const std::string mime = encoded ? t.mime : std::string();
        w.u32(static_cast<uint32_t>(mime.size()));
        w.bytes(mime.data(), mime.size());
        const std::vector<uint8_t>& data = encoded ? t.encoded : t.rgba;
        w.u64(data.size());
        w.bytes(data.data(), data.size());
      }
    }
    w.end();
  }
  if (version == kAerFormatVersionGeo) {
    const DemInfo& d = bake.dem;
    w.begin("GEOR");
    for (const std::string* s : {&d.driver, &d.data_type, &d.crs, &d.crs_authority, &d.crs_wkt}) {
      w.u32(static_cast<uint32_t>(s->size()));
      w.bytes(s->data(), s->size());
    }
    w.u8(d.geographic ? 1 : 0);
    w.u32(d.width);
    w.u32(d.height);
    for (double g : d.geotransform) w.f64(g);
    for (double v : {d.cell_x_m, d.cell_y_m, d.origin_x, d.origin_y, d.linear_unit_m}) w.f64(v);
    w.u8(d.has_nodata ? 1 : 0);
    w.f64(d.nodata);
    w.u64(d.valid_cells);
    for (double v : {d.min_z, d.max_z, d.z_scale}) w.f64(v);
    w.end();
  }
}

// packShading's bytes where the bake's version packs its values, else none.
std::vector<uint8_t> packedShading(const Bake& bake) {
  return aerFormatVersion(bake) >= 6 ? packShading(bake) : std::vector<uint8_t>();
}

// A bake's file before it is written: its packed values, and from a pass that only counts, its
// sections' lengths and its size.
struct Layout {
  std::vector<uint8_t> packed;
  std::vector<uint64_t> lengths;
  uint64_t size = 0;
};

Layout layoutOf(const Bake& bake) {
  Layout layout;
  layout.packed = packedShading(bake);
  Sink counter;
  Writer count(counter);
  writeBake(count, bake, 0, layout.packed);
  layout.lengths = count.lengths();
  layout.size = counter.size() + kTrailerBytes;
  return layout;
}

// Writes the whole file into out, as layout says: the bytes, then the checksum.
void streamAer(const Bake& bake, const Layout& layout, const Sink::Out& out) {
  Sink sink(out, aerFormatVersion(bake));
  Writer w(sink, layout.lengths);
  writeBake(w, bake, layout.size, layout.packed);
  const uint64_t checksum = sink.hash();
  uint8_t trailer[8];
  for (int i = 0; i < 8; ++i) trailer[i] = static_cast<uint8_t>(checksum >> (8 * i));
  sink.putUnhashed(trailer, 8);
  sink.flush();
  if (sink.size() != layout.size)
    throw std::logic_error("the .aer writer wrote " + std::to_string(sink.size()) + " bytes, not " +
                           std::to_string(layout.size));
}

}  // namespace

std::vector<uint8_t> serializeAer(const Bake& bake) {
  const Layout layout = layoutOf(bake);
  std::vector<uint8_t> bytes;
  bytes.reserve(layout.size);
  streamAer(bake, layout, [&](const void* data, size_t n) {
    const uint8_t* p = static_cast<const uint8_t*>(data);
    bytes.insert(bytes.end(), p, p + n);
  });
  return bytes;
}

Bake deserializeAer(const uint8_t* data, size_t size, const std::string& name) {
  const Reader whole(data, size, name);
  const auto fail = [&](const std::string& why) { whole.fail(why); };
  if (size == 0) fail("empty file, not an aer file");
  if (std::memcmp(data, kMagic, std::min(size, sizeof kMagic)) != 0) fail("not an aer file");
  if (size < kHeaderBytes) fail("truncated (" + std::to_string(size) + " bytes)");
  uint32_t version = 0;
  for (int i = 0; i < 4; ++i) version |= static_cast<uint32_t>(data[8 + i]) << (8 * i);
  if (version < kAerFormatVersionPaper || version > kAerFormatVersionAppearance)
    fail("format version " + std::to_string(version) + ", this aer reads " +
         std::to_string(kAerFormatVersionPaper) + " to " +
         std::to_string(kAerFormatVersionAppearance) +
         (version > 0 && version < kAerFormatVersionPaper ? " (bake the mesh again)" : ""));
  uint64_t declared = 0;
  for (int i = 0; i < 8; ++i) declared |= static_cast<uint64_t>(data[12 + i]) << (8 * i);
  if (size < declared)
    fail("truncated (" + std::to_string(size) + " of " + std::to_string(declared) + " bytes)");
  if (size > declared)
    fail("corrupted (" + std::to_string(size - declared) + " bytes after the declared end)");
  if (size < kHeaderBytes + kTrailerBytes) fail("corrupted (file size field)");
  uint64_t stored = 0;
  for (int i = 0; i < 8; ++i) stored |= static_cast<uint64_t>(data[size - 8 + i]) << (8 * i);
  if (aerChecksum(version, data, size - kTrailerBytes) != stored)
    fail("corrupted (checksum mismatch)");

  Reader r(data + kHeaderBytes, size - kHeaderBytes - kTrailerBytes, name);
  Bake bake;
  {
    Reader s = r.section("PARM");
    bake.params = readParams(s, version);
    s.finish();
  }
  {
    Reader s = r.section("SRCH");
    bake.source_hash = s.u64("source hash");
    s.finish();
  }
  {
    Reader s = r.section("MESH");
    const uint32_t vertex_count = s.u32("vertex count");
    const uint32_t face_count = s.u32("face count");
    const uint8_t features = s.u8("feature flag");
    if (features > 1) s.corrupt("feature flag is " + std::to_string(features));
    s.array32(bake.mesh.positions, 3ull * vertex_count, "positions");
    s.array32(bake.mesh.indices, 3ull * face_count, "indices");
    if (features) s.array8(bake.mesh.face_feature, face_count, "face features");
    s.finish();
    try {
      bake.mesh.validate();
    } catch (const Error& e) {
      s.corrupt(std::string("mesh: ") + e.what());
    }
  }
  const uint32_t vertex_count = bake.mesh.vertexCount();
  const uint32_t face_count = bake.mesh.faceCount();
  {
    Reader s = r.section("VNRM");
    s.array32(bake.vertex_normals, 3ull * vertex_count, "vertex normals");
    s.finish();
    if (!allFinite(bake.vertex_normals)) s.corrupt("non-finite vertex normal");
  }
  {
    Reader s = r.section("SHAD");
    const uint32_t levels = s.u32("level count");
    if (levels < 1 || levels > kMaxLevels) s.corrupt(std::to_string(levels) + " levels");
    const uint32_t values = bake.perVertex() ? vertex_count : face_count;
    bake.shading.resize(levels);
    for (LevelShading& level : bake.shading) {
      level.exposure = s.f32("exposure");
      level.shadow_fraction = s.f32("shadow fraction");
      if (!(level.exposure > 0.0f) || !std::isfinite(level.exposure) ||
          !(level.shadow_fraction >= 0.0f && level.shadow_fraction <= 1.0f))
        s.corrupt("exposure or shadow fraction out of range");
      if (version < 6) s.array8(level.value, values, "shading values");
    }
    if (version >= 6) {
      const uint8_t codec = s.u8("shading codec");
      if (codec != kShadingDeflate && codec != kShadingRaw)
        s.corrupt("shading codec " + std::to_string(codec));
      std::vector<std::vector<uint8_t>> streams(levels);
      for (std::vector<uint8_t>& stream : streams) {
        const uint64_t length = s.u64("packed level length");
        s.array8(stream, length, "packed shading values");
      }
      bool bad = false;
#pragma omp parallel for schedule(dynamic, 1) reduction(|| : bad)
      for (int l = 0; l < int(levels); ++l) {
        const std::vector<uint8_t>& stream = streams[size_t(l)];
        std::vector<uint8_t>& value = bake.shading[size_t(l)].value;
        if (codec == kShadingRaw) {
          bad = bad || stream.size() != values;
          if (!bad) value = stream;
        } else {
          value.resize(values);
          uLongf out_size = static_cast<uLongf>(values);
          uLong in_size = static_cast<uLong>(stream.size());
          bad = bad || uncompress2(value.data(), &out_size, stream.data(), &in_size) != Z_OK ||
                out_size != values || in_size != stream.size();
        }
        if (bad) continue;
        uint8_t previous = 0;
        for (uint8_t& v : value) v = previous = static_cast<uint8_t>(previous + v);
      }
      if (bad) s.corrupt("packed shading values");
    }
    s.finish();
  }
  {
    Reader s = r.section("SUMM");
    const uint32_t levels = s.u32("level count");
    if (levels != bake.levelCount())
      s.corrupt(std::to_string(levels) + " level summaries for " +
                std::to_string(bake.levelCount()) + " levels");
    bake.summary.resize(levels);
    for (LevelSummary& level : bake.summary) {
      level.patch_count = s.u32("patch count");
      level.dominant_min = s.u32("dominant min");
      level.dominant_max = s.u32("dominant max");
      level.dominant_count = s.u32("dominant count");
      if (level.dominant_count > level.patch_count || level.patch_count > face_count ||
          level.dominant_min > level.dominant_max)
        s.corrupt("level summary counts");
    }
    s.finish();
  }
  {
    Reader s = r.section("PART");
    WeightParts& parts = bake.weight_parts;
    const uint32_t count = s.u32("part count");
    parts.level_count = s.u32("part level count");
    if (count == 0 || count > face_count)
      s.corrupt(std::to_string(count) + " weight parts for " + std::to_string(face_count) +
                " faces");
    if (parts.level_count != bake.levelCount())
      s.corrupt("weight parts of " + std::to_string(parts.level_count) + " levels for " +
                std::to_string(bake.levelCount()) + " levels");
    bool magnification = false;
    if (version >= 4) {
      const uint8_t form = s.u8("part form");
      if (form > 1) s.corrupt("part form is " + std::to_string(form));
      magnification = form == 1;
    }
    s.array32(parts.centroid, 3ull * count, "part centroids");
    s.array32(parts.vector_area, 3ull * count, "part vector areas");
    s.array32(parts.face_count, count, "part face counts");
    if (magnification) {
      s.array32(parts.area, count, "part areas");
      s.array32(parts.level_area, parts.level_count, "level areas");
    } else {
      s.array32(parts.dominant_count, parts.level_count, "part dominant counts");
      s.array32(parts.level_patch, uint64_t(parts.level_count) * count, "part level patches");
    }
    s.finish();
    try {
      parts.validate(face_count);
    } catch (const Error& e) {
      s.corrupt(e.what());
    }
    if (magnification != bake.perVertex()) s.corrupt("weight parts of the other style");
    for (uint32_t l = 0; l < parts.level_count && !magnification; ++l)
      if (parts.dominant_count[l] != bake.summary[l].dominant_count)
        s.corrupt("level " + std::to_string(l + 1) +
                  ": weight parts and level summary disagree on dominant patches");
  }
  {
    Reader s = r.section("GEOM");
    bake.sphere.center = s.vec3("sphere centre");
    bake.sphere.radius = s.f32("sphere radius");
    bake.mean_face_area = s.f32("mean face area");
    s.finish();
  }
  if (version == kAerFormatVersionAppearance) {
    Reader s = r.section("APPR");
    Appearance& a = bake.mesh.appearance;
    const uint8_t flags = s.u8("appearance flags");
    if (flags == 0 || flags > 3) s.corrupt("appearance flags " + std::to_string(flags));
    const size_t corners = size_t(3) * face_count;
    if (flags & 1) s.array8(a.corner_colors, 4 * uint64_t(corners), "corner colours");
    if (flags & 2) {
      s.array32(a.corner_uvs, 2 * uint64_t(corners), "texture coordinates");
      std::vector<uint8_t> le;
      s.array8(le, 2 * uint64_t(face_count), "face textures");
      a.face_texture.resize(face_count);
      for (size_t f = 0; f < face_count; ++f)
        a.face_texture[f] = static_cast<uint16_t>(le[2 * f] | (le[2 * f + 1] << 8));
      const uint32_t count = s.u32("texture count");
      if (count > kMaxTextures) s.corrupt(std::to_string(count) + " textures");
      a.textures.resize(count);
      for (Texture& t : a.textures) {
        t.name = s.text("texture name");
        t.width = s.u32("texture width");
        t.height = s.u32("texture height");
        const uint8_t wrap[2] = {s.u8("texture wrap"), s.u8("texture wrap")};
        if (wrap[0] > 2 || wrap[1] > 2) s.corrupt("texture wrap mode out of range");
        t.wrap_s = static_cast<TextureWrap>(wrap[0]);
        t.wrap_t = static_cast<TextureWrap>(wrap[1]);
        const std::string mime = s.text("texture type");
        const uint64_t length = s.u64("texture length");
        if (mime.empty()) {
          if (t.width == 0 || t.height == 0 || t.width > 16384 || t.height > 16384 ||
              length != uint64_t(4) * t.width * t.height)
            s.corrupt("texture " + t.name + " has " + std::to_string(length) + " bytes for " +
                      std::to_string(t.width) + "x" + std::to_string(t.height));
          s.array8(t.rgba, length, "texture pixels");
        } else {
          if (mime != "image/png" && mime != "image/jpeg") s.corrupt("texture type " + mime);
          std::vector<uint8_t> bytes;
          s.array8(bytes, length, "texture image");
          Texture decoded;
          std::string why;
          if (!decodeTexture(
                  std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()),
                  decoded, why) ||
              decoded.width != t.width || decoded.height != t.height)
            s.corrupt("texture " + t.name + ": " + (why.empty() ? "size differs" : why));
          t.rgba = std::move(decoded.rgba);
          t.encoded = std::move(bytes);
          t.mime = mime;
        }
      }
    }
    s.finish();
    try {
      a.validate(face_count);
    } catch (const Error& e) {
      s.corrupt(e.what());
    }
  }
  if (version == kAerFormatVersionGeo) {
    Reader s = r.section("GEOR");
    DemInfo& d = bake.dem;
    for (std::string* t : {&d.driver, &d.data_type, &d.crs, &d.crs_authority, &d.crs_wkt})
      *t = s.text("DEM text");
    const uint8_t geographic = s.u8("geographic flag");
    d.width = s.u32("DEM width");
    d.height = s.u32("DEM height");
    for (double& g : d.geotransform) g = s.f64("geotransform");
    for (double* v : {&d.cell_x_m, &d.cell_y_m, &d.origin_x, &d.origin_y, &d.linear_unit_m})
      *v = s.f64("DEM grid value");
    const uint8_t has_nodata = s.u8("nodata flag");
    d.nodata = s.f64("nodata");
    d.valid_cells = s.u64("valid cells");
    for (double* v : {&d.min_z, &d.max_z, &d.z_scale}) *v = s.f64("DEM height value");
    s.finish();
    d.geographic = geographic == 1;
    d.has_nodata = has_nodata == 1;
    const double* g = d.geotransform;
    bool ok = geographic <= 1 && has_nodata <= 1 && d.width >= 2 && d.height >= 2 &&
              d.valid_cells <= uint64_t(d.width) * d.height && g[1] != 0.0 && g[5] != 0.0 &&
              g[2] == 0.0 && g[4] == 0.0 && d.cell_x_m > 0.0 && d.cell_y_m > 0.0 &&
              d.linear_unit_m > 0.0 && d.z_scale > 0.0;
    for (double v : {g[0], g[1], g[3], g[5], d.cell_x_m, d.cell_y_m, d.origin_x, d.origin_y,
                     d.linear_unit_m, d.z_scale, d.min_z, d.max_z})
      ok = ok && std::isfinite(v);
    if (!ok) s.corrupt("DEM grid out of range");
    bake.from_dem = true;
  }
  if (r.remaining() != 0)
    r.corrupt(std::to_string(r.remaining()) + " bytes after the last section");
  return bake;
}

namespace {

EnhancementBytes storedBytes(const Bake& bake, const std::vector<uint8_t>& packed) {
  EnhancementBytes b;
  if (aerFormatVersion(bake) >= 6) {
    b.shading = 1 + packed.size();  // codec, per level length and stream
  } else {
    for (const LevelShading& s : bake.shading) b.shading += s.value.size();
  }
  const WeightParts& p = bake.weight_parts;
  const bool v4 = aerFormatVersion(bake) >= 4;
  b.summaries =
      4 + 8ull * bake.levelCount()       // SHAD: level count, exposure, shadow share
      + 4 + 16ull * bake.summary.size()  // SUMM
      + 8 + (v4 ? 1 : 0) +               // PART
      4ull * (p.centroid.size() + p.vector_area.size() + p.face_count.size() +
              p.dominant_count.size() + p.level_patch.size() + p.area.size() + p.level_area.size());
  return b;
}

}  // namespace

EnhancementBytes enhancementBytes(const Bake& bake) {
  return storedBytes(bake, packedShading(bake));
}

uint64_t writeAer(const std::string& path, const Bake& bake, const ProgressCallback& progress,
                  EnhancementBytes* stored) {
  // Streamed: a 10M-face bake's file is 295 MB, which a buffer would hold a second time (and
  // fault in page by page) only to copy it out again.
  const Layout layout = layoutOf(bake);
  if (stored != nullptr) *stored = storedBytes(bake, layout.packed);
  writeFileAtomicStreamed(
      path, layout.size, [&](const ChunkWriter& write) { streamAer(bake, layout, write); },
      progress);
  return layout.size;
}

Bake readAer(const std::string& path) {
  const MappedFile file(path);  // mapped: the bytes are not held twice while parsing
  return deserializeAer(file.data(), file.size(), path);
}

bool isAerFile(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return false;
  FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) return false;
  char head[sizeof kMagic];
  const size_t n = std::fread(head, 1, sizeof head, file);
  std::fclose(file);
  return n == sizeof head && std::memcmp(head, kMagic, sizeof head) == 0;
}

}  // namespace aer
