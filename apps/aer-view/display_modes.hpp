#pragma once
// The viewer's debug views: one level's baked shading alone (drawn by the renderer,
// RenderParams::solo_level), and as one colour per face (Renderer::setFaceColors) the patches of
// a level and the smooth regions. Colours are RGBA8 words, R in the low byte.
#include <cstdint>
#include <string>
#include <vector>

#include "aer/bake.hpp"
#include "aer/hierarchy.hpp"

namespace aer::view {

enum class DisplayMode {
  kFinal,          // the method's image
  kLevelShading,   // SPEC §4 / §8.3: one level's shading alone (RenderParams::solo_level)
  kPatches,        // SPEC §2: the patches of one level, each its own colour (dominant ones bright)
  kSmoothRegions,  // SPEC §2.5: regions of more than one face in colours, single faces grey
};
const char* displayModeName(DisplayMode mode);
// The option names: "final", "level", "patches", "smooth"; parse throws aer::Error naming them.
const char* displayModeOption(DisplayMode mode);
DisplayMode parseDisplayMode(const std::string& name);
// Whether the mode needs the Hierarchy (not stored in .aer files).
bool needsHierarchy(DisplayMode mode);

// A stable colour for an id (hashed hue; saturation and value kept readable on dark and light).
uint32_t idColor(uint32_t id);

// hierarchy.levels[level]: dominant patches in their id colour, the others dimmed to a third.
std::vector<uint32_t> patchColors(const Hierarchy& hierarchy, uint32_t level);
// hierarchy.smooth: regions of two or more faces in their id colour, single faces mid grey.
std::vector<uint32_t> smoothRegionColors(const Hierarchy& hierarchy);

}  // namespace aer::view
