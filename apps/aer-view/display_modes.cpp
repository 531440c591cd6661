// Per-face colours of the viewer's debug views (display_modes.hpp).
#include "display_modes.hpp"

#include <algorithm>
#include <cmath>

#include "aer/error.hpp"

namespace aer::view {

namespace {

uint32_t pack(float r, float g, float b) {
  auto byte = [](float c) { return uint32_t(std::lround(255.0f * std::clamp(c, 0.0f, 1.0f))); };
  return byte(r) | (byte(g) << 8) | (byte(b) << 16) | (255u << 24);
}

uint32_t grey(uint8_t v) {
  return uint32_t(v) * 0x010101u | (255u << 24);
}

uint64_t splitmix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

}  // namespace

const char* displayModeName(DisplayMode mode) {
  switch (mode) {
    case DisplayMode::kFinal:
      return "final image";
    case DisplayMode::kLevelShading:
      return "one level's baked shading";
    case DisplayMode::kPatches:
      return "patches of a level";
    case DisplayMode::kSmoothRegions:
      return "smooth regions";
  }
  return "?";
}

const char* displayModeOption(DisplayMode mode) {
  switch (mode) {
    case DisplayMode::kFinal:
      return "final";
    case DisplayMode::kLevelShading:
      return "level";
    case DisplayMode::kPatches:
      return "patches";
    case DisplayMode::kSmoothRegions:
      return "smooth";
  }
  return "?";
}

DisplayMode parseDisplayMode(const std::string& name) {
  for (DisplayMode m : {DisplayMode::kFinal, DisplayMode::kLevelShading, DisplayMode::kPatches,
                        DisplayMode::kSmoothRegions}) {
    if (name == displayModeOption(m)) return m;
  }
  throw Error("--display: unknown mode \"" + name + "\" (choose final, level, patches or smooth)");
}

bool needsHierarchy(DisplayMode mode) {
  return mode == DisplayMode::kPatches || mode == DisplayMode::kSmoothRegions;
}

uint32_t idColor(uint32_t id) {
  const uint64_t h = splitmix64(id);
  const float hue = float(h & 0xffff) / 65536.0f;
  const float saturation = 0.45f + 0.4f * float((h >> 16) & 0xff) / 255.0f;
  const float value = 0.7f + 0.3f * float((h >> 24) & 0xff) / 255.0f;
  // HSV -> RGB
  const float h6 = hue * 6.0f;
  const int sector = int(h6) % 6;
  const float f = h6 - std::floor(h6);
  const float p = value * (1.0f - saturation), q = value * (1.0f - saturation * f),
              t = value * (1.0f - saturation * (1.0f - f));
  switch (sector) {
    case 0:
      return pack(value, t, p);
    case 1:
      return pack(q, value, p);
    case 2:
      return pack(p, value, t);
    case 3:
      return pack(p, q, value);
    case 4:
      return pack(t, p, value);
    default:
      return pack(value, p, q);
  }
}

std::vector<uint32_t> patchColors(const Hierarchy& hierarchy, uint32_t level) {
  const Level& l = hierarchy.levels.at(level);
  std::vector<uint32_t> patch_color(l.patchCount());
  for (uint32_t p = 0; p < l.patchCount(); ++p) {
    uint32_t c = idColor(p);
    if (!l.isDominant(p)) {  // a third of the brightness: the dominant scale stands out
      const uint32_t r = (c & 0xff) / 3, g = ((c >> 8) & 0xff) / 3, b = ((c >> 16) & 0xff) / 3;
      c = r | (g << 8) | (b << 16) | (255u << 24);
    }
    patch_color[p] = c;
  }
  std::vector<uint32_t> colors(l.face_patch.size());
  for (size_t f = 0; f < colors.size(); ++f) colors[f] = patch_color[l.face_patch[f]];
  return colors;
}

std::vector<uint32_t> smoothRegionColors(const Hierarchy& hierarchy) {
  const SmoothRegions& s = hierarchy.smooth;
  std::vector<uint32_t> colors(s.face_region.size());
  for (size_t f = 0; f < colors.size(); ++f) {
    const uint32_t r = s.face_region[f];
    colors[f] = s.region_size[r] >= 2 ? idColor(r) : grey(110);
  }
  return colors;
}

}  // namespace aer::view
