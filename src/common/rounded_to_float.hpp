#pragma once
// A double vector rounded to float and back, as a float array would hold it.
#include <glm/vec3.hpp>

namespace aer {

// Each component goes through a float the compiler must hold. Written as dvec3(glm::vec3(v)),
// GCC 12's SLP vectorizer (-O2 and up) drops the rounding of the components it pairs (x and y
// of a face's centroid; clang, and GCC with -fno-tree-slp-vectorize, keep it): the adaptive
// bake's face pieces made from the mesh then differed in their last bits from the same faces'
// stored points (src/bake/adaptive.cpp facePiece), which they must equal.
inline glm::dvec3 roundedToFloat(const glm::dvec3& v) {
  float f[3] = {float(v.x), float(v.y), float(v.z)};
  for (float& c : f) asm volatile("" : "+m"(c));  // no pass may see through the float
  return {f[0], f[1], f[2]};
}

}  // namespace aer
