// The hillshade methods (baselines.hpp [SECTION] Hillshade): the CPU reference of
// src/gl/shaders/hillshade.frag.glsl.
#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

#include "aer/baselines.hpp"

namespace aer {

GroundFrame groundFrame(glm::vec3 up) {
  // The orbit's frame: north is what a view straight down shows at the top (orbitPose).
  const OrbitFrame f = orbitFrame(up);
  return {f.side, -f.front, f.up};
}

glm::vec3 hillshadeLight(const GroundFrame& frame, float azimuth_deg, float altitude_deg) {
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  const double az = double(azimuth_deg) * kDeg, alt = double(altitude_deg) * kDeg;
  const glm::dvec3 l = std::cos(alt) * (std::sin(az) * glm::dvec3(frame.east) +
                                        std::cos(az) * glm::dvec3(frame.north)) +
                       std::sin(alt) * glm::dvec3(frame.up);
  return glm::vec3(glm::normalize(l));
}

float hillshadeValue(glm::vec3 n, const GroundFrame& frame, const HillshadeParams& params,
                     bool multidirectional) {
  if (!multidirectional)
    return std::max(0.0f,
                    glm::dot(n, hillshadeLight(frame, params.azimuth_deg, params.altitude_deg)));
  const float a = glm::dot(n, frame.east), b = glm::dot(n, frame.north);
  const float g2 = a * a + b * b;
  if (g2 < 1e-12f) return std::sin(params.altitude_deg * 3.14159265f / 180.0f);
  const float w[4] = {0.5f * g2 + a * b, a * a, 0.5f * g2 - a * b, b * b};
  float sum = 0.0f;
  for (int k = 0; k < 4; ++k)
    sum += w[k] * std::max(0.0f, glm::dot(n, hillshadeLight(frame, kMultiHillshadeAzimuths[k],
                                                            params.altitude_deg)));
  return sum / (2.0f * g2);
}

}  // namespace aer
