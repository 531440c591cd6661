#version 450 core
// The terrain users' reference (issue 26): a fixed directional light in the model's frame, as
// `gdaldem hillshade` computes it from a DEM's gradient, here from the interpolated vertex
// normal n. With the light L at azimuth az (clockwise from north) and altitude alt,
// L = cos(alt) (sin(az) east + cos(az) north) + sin(alt) up:
//   single (gdaldem hillshade):        I = albedo * max(0, n . L)
//   multi (gdaldem -multidirectional): four lights at 225, 270, 315 and 360 degrees, weighted
//     by the aspect as Mark (1992) and GDAL do: with a = n . east, b = n . north,
//     w225 = (a^2 + b^2) / 2 + a b, w270 = a^2, w315 = (a^2 + b^2) / 2 - a b, w360 = b^2,
//     I = albedo * sum_k w_k max(0, n . L_k) / (2 (a^2 + b^2)); flat ground: sin(alt).
// Uniforms:
uniform vec3 u_albedo;   // linear RGB
uniform bool u_multi;    // multidirectional
uniform vec3 u_light[4]; // single: [0] is L; multi: the lights at 225, 270, 315, 360 degrees
uniform vec3 u_east;     // the model's ground frame (baselines.hpp groundFrame), unit
uniform vec3 u_north;
uniform float u_sin_altitude;

in vec3 v_position;
in vec3 v_normal;
layout(location = 0) out vec4 o_color;
#include "surface_colour.frag.glsl"

void main() {
  vec3 n = normalize(v_normal);
  float value;
  if (!u_multi) {
    value = max(0.0, dot(n, u_light[0]));
  } else {
    float a = dot(n, u_east), b = dot(n, u_north);
    float g2 = a * a + b * b;
    if (g2 < 1e-12) {
      value = u_sin_altitude;
    } else {
      vec4 w = vec4(0.5 * g2 + a * b, a * a, 0.5 * g2 - a * b, b * b);
      vec4 shade = max(vec4(dot(n, u_light[0]), dot(n, u_light[1]), dot(n, u_light[2]),
                            dot(n, u_light[3])),
                       0.0);
      value = dot(w, shade) / (2.0 * g2);
    }
  }
  o_color = vec4(surfaceColour() * u_albedo * value, 1.0);
}
