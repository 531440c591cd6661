// libFuzzer target: the .aer reader (deserializeAer) and what a read bake feeds on the CPU.
//
// Most mutations of a .aer only break its checksum, which the reader tests before anything else;
// to reach the section parsers, every input is read twice: once as it is (magic, version, size
// and checksum checks), once "repaired" with the size field and checksum recomputed, so that the
// bytes in between are what gets parsed. Whatever the reader accepts must survive what
// `aer render` and `aer export` do with it on the CPU (camera, per-frame weights, colours) and
// serialise back to the same bytes (DESIGN: .aer files are deterministic; a version-6 file, one
// round later). Anything but aer::Error is a finding.
#include <cstdint>
#include <cstring>
#include <vector>

#include "aer/bake.hpp"
#include "aer/camera.hpp"
#include "aer/error.hpp"
#include "aer/weights.hpp"

namespace {

constexpr size_t kHeaderBytes = 8 + 4 + 8;  // magic, version, file size
constexpr size_t kTrailerBytes = 8;         // FNV-1a 64 of everything before it

void readAndUse(const uint8_t* data, size_t size) {
  aer::Bake bake;
  try {
    bake = aer::deserializeAer(data, size, "fuzz.aer");
  } catch (const aer::Error&) {
    return;
  }
  const std::vector<uint8_t> again = aer::serializeAer(bake);
  if (again.size() != size || std::memcmp(again.data(), data, size) != 0) {
    // A file of the version aer writes for this bake must be aer's own bytes, but for versions
    // 6 and 7, whose deflate streams take more than one form (a stream's last byte's padding
    // bits, the raw codec, another deflater's choices): one round later the bytes are aer's own,
    // and stay.
    uint32_t version = 0;
    for (int i = 0; i < 4; ++i) version |= uint32_t{data[8 + i]} << (8 * i);
    if (version == aer::aerFormatVersion(bake) && version < 6) __builtin_trap();
    const aer::Bake back = aer::deserializeAer(again.data(), again.size(), "again.aer");
    if (aer::serializeAer(back) != again) __builtin_trap();
  }
  try {
    const aer::CameraPose pose = aer::orbitPose(bake.sphere, aer::OrbitParams{});
    const aer::Camera camera = aer::makeCamera(pose, bake.sphere);
    const aer::FrameWeights weights = aer::computeFrameWeights(bake, camera, 64, 64);
    // `aer export`'s CPU frame: per face (paper) or per vertex with the view-light mix (adaptive).
    (void)aer::frameColours(bake, weights, camera, 64, glm::vec3(1.0f), aer::ColourAt::kVertex);
  } catch (const aer::Error&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  readAndUse(data, size);
  if (size < kHeaderBytes + kTrailerBytes) return 0;
  std::vector<uint8_t> repaired(data, data + size);
  for (int i = 0; i < 8; ++i) repaired[12 + i] = static_cast<uint8_t>(uint64_t{size} >> (8 * i));
  uint32_t version = 0;
  for (int i = 0; i < 4; ++i) version |= uint32_t{repaired[8 + i]} << (8 * i);
  const uint64_t checksum = aer::aerChecksum(version, repaired.data(), size - kTrailerBytes);
  for (int i = 0; i < 8; ++i)
    repaired[size - kTrailerBytes + i] = static_cast<uint8_t>(checksum >> (8 * i));
  readAndUse(repaired.data(), repaired.size());
  return 0;
}
