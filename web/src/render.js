// WebGL2 drawing of aer's web viewer: the adaptive style's frame (src/gl/shaders/aer.vert.glsl
// and aer.frag.glsl with AER_PER_VERTEX 1, in GLSL ES 3.00) and the Lambert headlight
// (lambert.frag.glsl), from the attributes of glb.js, with the uniforms renderer.cpp sets; a
// coloured model (SPEC §11) times its COLOR_0 and base colour textures in the same pass
// (AER_ALBEDO), one draw per texture group.
import { eyeHomogeneous, multiply, orbitFrame, projectionMatrix, viewMatrix } from "./camera.js";
import { viewLightUniforms } from "./weights.js";

const kVertexShader = `#version 300 es
// aer.vert.glsl (AER_PER_VERTEX 1): e = sum_l w_l E_l / mid, or with gains (SPEC §9)
// e = sum_l g_l toneLogit(E_l), interpolated; the view light's normal moves toward the smoothed
// one where faces shrink below the mix target.
uniform mat4 u_view_projection;
uniform vec3 u_position_offset;  // dequantisation: p = offset + scale * q
uniform float u_position_scale;
uniform vec4 u_level_blend[2];   // blend of level 4 i + c in component c, divided by mid
uniform vec4 u_depth_axis;       // z = dot(p, xyz) + w
uniform float u_face_depth;      // where a face spans the view light's target
uniform bool u_mix_normals;      // aer: true; Lambert: the vertex normal alone
uniform bool u_gains;            // SPEC §9
uniform vec2 u_tone;             // (floor, logit((mid - floor) / (1 - floor)))
uniform float u_bound;           // SPEC §9's B
uniform vec4 u_eye;
uniform float u_view_blend;
uniform float u_exposure;        // 1 without gains
uniform float u_bright_share;    // weights.hpp FrameWeights::bright_share
uniform float u_fade_edge;
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec4 a_levels0;
layout(location = 3) in vec4 a_levels1;  // (0, 0, 0, 1) when absent: u_level_blend[1] is 0
layout(location = 4) in vec3 a_smooth_normal;
layout(location = 5) in vec4 a_color;  // COLOR_0, linear; (1, 1, 1, 1) when absent
layout(location = 6) in vec2 a_uv;
out vec3 v_position;
out vec3 v_normal;
out float v_enhancement;
out vec3 v_color;  // SPEC §11: the surface colour, sRGB-encoded as the native renderer takes it
out vec2 v_uv;
vec3 encode(vec3 linear) {
  vec3 c = clamp(linear, 0.0, 1.0);
  return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(0.0031308, c));
}
vec4 toneLogit(vec4 value) {
  const float kHalfStep = 0.5 / 255.0;
  vec4 e = clamp(value, u_tone.x + kHalfStep, 1.0 - kHalfStep);
  return log((e - u_tone.x) / (1.0 - e)) - u_tone.y;
}
// weights.hpp tanhPade.
float tanhPade(float t) {
  float c = clamp(t, -3.0, 3.0);
  return c * (27.0 + c * c) / (27.0 + 9.0 * c * c);
}
void main() {
  vec3 p = u_position_offset + u_position_scale * a_position;
  v_position = p;
  v_color = encode(a_color.rgb);
  v_uv = a_uv;
  float z = max(dot(p, u_depth_axis.xyz) + u_depth_axis.w, 1e-20);
  v_normal = u_mix_normals
      ? mix(a_normal, a_smooth_normal, clamp(1.0 - u_face_depth / z, 0.0, 1.0))
      : a_normal;
  float n_dot_v = abs(dot(normalize(v_normal), normalize(u_eye.xyz - p * u_eye.w)));
  if (u_gains) {
    vec4 gained = toneLogit(a_levels0) * u_level_blend[0];
    // weights.hpp coarseExponent: the coarse levels (4 and up) lighten at most to near white;
    // -log of the exposed view light serves both bounds (log(w / x) = log(w) + that).
    float headroom = -log(max(u_exposure * n_dot_v, 1e-3));
    float coarse = gained.w + dot(toneLogit(a_levels1), u_level_blend[1]);
    if (coarse > 0.0) {
      float b = clamp(log(1.05) + headroom, 1e-3, max(u_bound, 1e-3));
      coarse = b * tanhPade(coarse / b);
    } else {
      coarse *= 1.15;
    }
    float e = gained.x + gained.y + gained.z + coarse;
    // weights.hpp brightBound, then the bounded modulation.
    float white = clamp(log(1.1) + headroom, min(0.1, u_bound), u_bound);
    float bound = e > 0.0 ? mix(u_bound, white, u_bright_share) : u_bound;
    v_enhancement = exp(bound * tanhPade(e / bound)) - 1.0;
  } else {
    v_enhancement = dot(a_levels0, u_level_blend[0]) + dot(a_levels1, u_level_blend[1]) +
        u_view_blend - 1.0;
  }
  // The modulation's fade toward occluding contours, at the vertex (aer.vert.glsl).
  v_enhancement *= u_exposure * smoothstep(0.0, u_fade_edge, n_dot_v);
  gl_Position = u_view_projection * vec4(p, 1.0);
}`;

// SPEC §11: the fragment stages' surface colour (the shaders' AER_ALBEDO, in the same pass).
const kSurfaceColour = `in vec3 v_color;
in vec2 v_uv;
uniform bool u_coloured;  // SPEC §11: times the surface colour (albedo_pass.cpp's, in this pass)
uniform bool u_textured;
uniform sampler2D u_texture;
vec3 surfaceColour() {
  if (!u_coloured) return vec3(1.0);
  vec3 c = v_color;
  if (u_textured) c *= texture(u_texture, v_uv).rgb;
  return c;
}`;

const kAerFragment = `#version 300 es
// aer.frag.glsl (AER_PER_VERTEX 1): I = albedo * min(1, V * M),
// M = 1 + (w_v + e - 1) smoothstep(0, 0.7, |n . v|), or with gains (SPEC §9)
// I = albedo * shoulder(exposure V M), M = 1 + (m - 1) smoothstep(0, 0.9, |n . v|), M - 1
// (times the exposure) formed per vertex, V = max(|n . v|, |n_face . v| / 2) on the faces that
// have the floor (u_face_floor; weights.hpp viewFloorFaces), else |n . v|.
precision highp float;
uniform vec4 u_eye;
uniform bool u_face_floor;
uniform vec3 u_albedo;
uniform bool u_gains;
uniform float u_exposure;
in vec3 v_position;
in vec3 v_normal;
in float v_enhancement;
out vec4 o_color;
${kSurfaceColour}
const float kFaceLightShare = 0.5;
const float kShoulder = 0.75;
void main() {
  vec3 n = normalize(v_normal);
  vec3 v = normalize(u_eye.xyz - v_position * u_eye.w);
  float view = abs(dot(n, v));
  if (u_face_floor) {
    vec3 face_normal = normalize(cross(dFdx(v_position), dFdy(v_position)));
    view = max(view, kFaceLightShare * abs(dot(face_normal, v)));
  }
  float value = view * (u_exposure + v_enhancement);
  if (u_gains && value > kShoulder) {
    float over = min((value - kShoulder) / (1.0 - kShoulder), 2.0);
    value = kShoulder + (1.0 - kShoulder) * (over - 0.25 * over * over);
  }
  o_color = vec4(surfaceColour() * u_albedo * min(1.0, value), 1.0);
}`;

const kLambertFragment = `#version 300 es
// lambert.frag.glsl: I = albedo * max(0, n . v).
precision highp float;
uniform vec4 u_eye;
uniform vec3 u_albedo;
in vec3 v_position;
in vec3 v_normal;
in float v_enhancement;
out vec4 o_color;
${kSurfaceColour}
void main() {
  vec3 n = normalize(v_normal);
  vec3 v = normalize(u_eye.xyz - v_position * u_eye.w);
  o_color = vec4(surfaceColour() * u_albedo * max(0.0, dot(n, v)), 1.0);
}`;

const kHillshadeFragment = `#version 300 es
// hillshade.frag.glsl: gdaldem hillshade (one light) or -multidirectional (four, by aspect).
precision highp float;
uniform vec3 u_albedo;
uniform bool u_multi;
uniform vec3 u_light[4];
uniform vec3 u_east;
uniform vec3 u_north;
uniform float u_sin_altitude;
in vec3 v_position;
in vec3 v_normal;
in float v_enhancement;
out vec4 o_color;
${kSurfaceColour}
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
                            dot(n, u_light[3])), 0.0);
      value = dot(w, shade) / (2.0 * g2);
    }
  }
  o_color = vec4(surfaceColour() * u_albedo * value, 1.0);
}`;

// baselines.hpp groundFrame and hillshadeLight: east, north, up of the model's up axis (the
// orbit's side, -front, up), and the light at an azimuth (degrees clockwise from north) and
// altitude.
function normalize3(v) {
  const l = Math.hypot(v[0], v[1], v[2]);
  return [v[0] / l, v[1] / l, v[2] / l];
}
export function groundFrame(upIn) {
  const f = orbitFrame(upIn);
  return { east: f.side, north: f.front.map((c) => -c), up: f.up };
}
export function hillshadeLight(frame, azimuthDeg, altitudeDeg) {
  const az = (azimuthDeg * Math.PI) / 180, alt = (altitudeDeg * Math.PI) / 180;
  const h = Math.cos(alt);
  return normalize3([0, 1, 2].map((k) =>
    h * (Math.sin(az) * frame.east[k] + Math.cos(az) * frame.north[k]) + Math.sin(alt) * frame.up[k]));
}

// An accessor's values as floats (glTF's rules for normalised integers), `components` a vertex.
function floats(acc) {
  const size = { 5120: 1, 5121: 1, 5122: 2, 5123: 2, 5126: 4 }[acc.componentType];
  const count = acc.count * acc.components;
  if (acc.componentType === 5126 && acc.stride === 4 * acc.components && acc.bytes.byteOffset % 4 === 0)
    return new Float32Array(acc.bytes.buffer, acc.bytes.byteOffset, count);
  const read = {
    5120: (d, o) => (acc.normalized ? Math.max(d.getInt8(o) / 127, -1) : d.getInt8(o)),
    5121: (d, o) => (acc.normalized ? d.getUint8(o) / 255 : d.getUint8(o)),
    5122: (d, o) => (acc.normalized ? Math.max(d.getInt16(o, true) / 32767, -1) : d.getInt16(o, true)),
    5123: (d, o) => (acc.normalized ? d.getUint16(o, true) / 65535 : d.getUint16(o, true)),
    5126: (d, o) => d.getFloat32(o, true),
  }[acc.componentType];
  const data = new DataView(acc.bytes.buffer, acc.bytes.byteOffset, acc.bytes.byteLength);
  const out = new Float64Array(count);
  for (let i = 0; i < acc.count; ++i)
    for (let k = 0; k < acc.components; ++k)
      out[i * acc.components + k] = read(data, i * acc.stride + k * size);
  return out;
}

// weights.hpp viewFloorFaces: a face whose vertex normals and smoothed normals all lie within 10
// degrees of its own normal is drawn without the view light's floor. Returns the model's indices
// with each group's faces without the floor first, then the others, and the groups with `plain`,
// the count of indices of the first kind.
export function viewFloorOrder(model) {
  const a = model.attributes;
  const p = floats(a.POSITION), n = floats(a.NORMAL), s = floats(a[model.aer.smooth_normal_attribute]);
  // Positions are translation + scale * stored (one positive scale): the same face normal.
  const minCosine = Math.cos((10 * Math.PI) / 180);
  // Whether normal m at vertex v lies within 10 degrees of (cx, cy, cz) of length `length`.
  const near = (m, v, cx, cy, cz, length) =>
    cx * m[v] + cy * m[v + 1] + cz * m[v + 2] >=
      minCosine * length * Math.sqrt(m[v] * m[v] + m[v + 1] * m[v + 1] + m[v + 2] * m[v + 2]);
  const idx = model.indices, out = new Uint32Array(idx.length);
  const groups = [];
  let at = 0;
  for (const g of model.groups) {
    const floor = new Uint8Array(g.count / 3);
    let plain = 0;
    for (let f = 0; f < floor.length; ++f) {
      const i0 = 3 * idx[g.first + 3 * f], i1 = 3 * idx[g.first + 3 * f + 1], i2 = 3 * idx[g.first + 3 * f + 2];
      const ax = p[i1] - p[i0], ay = p[i1 + 1] - p[i0 + 1], az = p[i1 + 2] - p[i0 + 2];
      const bx = p[i2] - p[i0], by = p[i2 + 1] - p[i0 + 1], bz = p[i2 + 2] - p[i0 + 2];
      const cx = ay * bz - az * by, cy = az * bx - ax * bz, cz = ax * by - ay * bx;
      const length = Math.sqrt(cx * cx + cy * cy + cz * cz);
      const keep = length > 0 && Number.isFinite(length) &&
        near(n, i0, cx, cy, cz, length) && near(n, i1, cx, cy, cz, length) &&
        near(n, i2, cx, cy, cz, length) && near(s, i0, cx, cy, cz, length) &&
        near(s, i1, cx, cy, cz, length) && near(s, i2, cx, cy, cz, length);
      floor[f] = keep ? 0 : 1;
      plain += keep ? 1 : 0;
    }
    const first = at;
    for (const pass of [0, 1])
      for (let f = 0; f < floor.length; ++f)
        if (floor[f] === pass) {
          const from = g.first + 3 * f;
          out[at++] = idx[from];
          out[at++] = idx[from + 1];
          out[at++] = idx[from + 2];
        }
    groups.push({ first, count: g.count, texture: g.texture, plain: 3 * plain });
  }
  return { indices: out, groups };
}

function compile(gl, type, source) {
  const shader = gl.createShader(type);
  gl.shaderSource(shader, source);
  gl.compileShader(shader);
  if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS))
    throw new Error("shader: " + gl.getShaderInfoLog(shader));
  return shader;
}

function program(gl, fragment) {
  const p = gl.createProgram();
  gl.attachShader(p, compile(gl, gl.VERTEX_SHADER, kVertexShader));
  gl.attachShader(p, compile(gl, gl.FRAGMENT_SHADER, fragment));
  gl.linkProgram(p);
  if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error("program: " + gl.getProgramInfoLog(p));
  const uniforms = {};
  const n = gl.getProgramParameter(p, gl.ACTIVE_UNIFORMS);
  for (let i = 0; i < n; ++i) {
    const name = gl.getActiveUniform(p, i).name.replace(/\[0\]$/, "");
    uniforms[name] = gl.getUniformLocation(p, name);
  }
  return { program: p, uniforms };
}

export class Renderer {
  // canvas: an HTMLCanvasElement; model: glb.js readGlb's. Throws Error without WebGL2.
  constructor(canvas, model) {
    const gl = canvas.getContext("webgl2", {
      antialias: false, alpha: false, depth: true, premultipliedAlpha: false,
      preserveDrawingBuffer: false, powerPreference: "high-performance",
    });
    if (!gl) throw new Error("this browser has no WebGL2");
    this.gl = gl;
    this.model = model;
    this.programs = {
      aer: program(gl, kAerFragment), lambert: program(gl, kLambertFragment),
      hillshade: program(gl, kHillshadeFragment),
    };
    this.vao = gl.createVertexArray();
    gl.bindVertexArray(this.vao);
    const attribute = (location, acc) => {
      const buffer = gl.createBuffer();
      gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
      gl.bufferData(gl.ARRAY_BUFFER, acc.bytes, gl.STATIC_DRAW);
      gl.enableVertexAttribArray(location);
      gl.vertexAttribPointer(location, acc.components, acc.componentType, acc.normalized, acc.stride, 0);
    };
    const a = model.attributes, aer = model.aer;
    attribute(0, a.POSITION);
    attribute(1, a.NORMAL);
    attribute(2, a[aer.level_attributes[0]]);
    if (aer.level_attributes.length > 1) attribute(3, a[aer.level_attributes[1]]);
    else gl.vertexAttrib4f(3, 0, 0, 0, 1);
    attribute(4, a[aer.smooth_normal_attribute]);
    if (a.COLOR_0) attribute(5, a.COLOR_0);
    else gl.vertexAttrib4f(5, 1, 1, 1, 1);
    if (a.TEXCOORD_0) attribute(6, a.TEXCOORD_0);
    else gl.vertexAttrib2f(6, 0, 0);
    this.textures = [];
    const order = viewFloorOrder(model);
    this.groups = order.groups;
    const index = gl.createBuffer();
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, index);
    gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, order.indices, gl.STATIC_DRAW);
    gl.bindVertexArray(null);
  }

  // Decodes the model's textures into GL textures (SPEC §11): the bytes as stored, without colour
  // management or premultiplication, rows top first as the native renderer uploads them. Before
  // the first draw of a textured model.
  async loadTextures() {
    const gl = this.gl;
    for (const t of this.model.textures) {
      const bitmap = await createImageBitmap(new Blob([t.bytes], { type: t.mime }), {
        premultiplyAlpha: "none", colorSpaceConversion: "none", imageOrientation: "none",
      });
      const texture = gl.createTexture();
      gl.bindTexture(gl.TEXTURE_2D, texture);
      gl.pixelStorei(gl.UNPACK_FLIP_Y_WEBGL, false);
      gl.pixelStorei(gl.UNPACK_PREMULTIPLY_ALPHA_WEBGL, false);
      gl.pixelStorei(gl.UNPACK_COLORSPACE_CONVERSION_WEBGL, gl.NONE);
      gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA8, gl.RGBA, gl.UNSIGNED_BYTE, bitmap);
      gl.generateMipmap(gl.TEXTURE_2D);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR_MIPMAP_LINEAR);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, t.wrapS);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, t.wrapT);
      this.textures.push(texture);
      bitmap.close();
    }
    gl.bindTexture(gl.TEXTURE_2D, null);
  }

  // One frame into the canvas's drawing buffer. method: "aer" | "lambert" | "hillshade" |
  // "hillshade-multi" (gdaldem's azimuth 315 and altitude 45); weights: weights.js
  // frameWeights for this camera and size; params: the weight params (band_view_target);
  // solo: a level index to show alone (aer), or -1.
  draw(camera, weights, options) {
    const gl = this.gl, model = this.model;
    const width = gl.drawingBufferWidth, height = gl.drawingBufferHeight;
    const { method, albedo, background, params, solo } = options;
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    gl.viewport(0, 0, width, height);
    gl.disable(gl.BLEND);
    gl.disable(gl.CULL_FACE);
    gl.disable(gl.DITHER);
    gl.enable(gl.DEPTH_TEST);
    gl.depthFunc(gl.LESS);
    gl.depthMask(true);
    gl.clearColor(background[0], background[1], background[2], 1);
    gl.clearDepth(1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    const vp = multiply(projectionMatrix(camera, width / height), viewMatrix(camera));
    const hillshade = method === "hillshade" || method === "hillshade-multi";
    const { program: p, uniforms: u } =
      this.programs[method === "lambert" || hillshade ? (hillshade ? "hillshade" : "lambert") : "aer"];
    gl.useProgram(p);
    gl.uniformMatrix4fv(u.u_view_projection, false, vp);
    gl.uniform3fv(u.u_position_offset, model.positionOffset);
    gl.uniform1f(u.u_position_scale, model.positionScale);
    gl.uniform4fv(u.u_eye, eyeHomogeneous(camera));
    gl.uniform3fv(u.u_albedo, albedo);
    if (hillshade) {
      const frame = groundFrame(model.aer.up ?? [0, 0, 1]);
      const multi = method === "hillshade-multi";
      const lights = multi ? [225, 270, 315, 360].map((az) => hillshadeLight(frame, az, 45))
        : [hillshadeLight(frame, 315, 45), [0, 0, 1], [0, 0, 1], [0, 0, 1]];
      gl.uniform1i(u.u_mix_normals, 0);
      gl.uniform1i(u.u_multi, multi ? 1 : 0);
      gl.uniform3fv(u.u_light, new Float32Array(lights.flat()));
      gl.uniform3fv(u.u_east, frame.east);
      gl.uniform3fv(u.u_north, frame.north);
      gl.uniform1f(u.u_sin_altitude, Math.sin(Math.PI / 4));
    } else if (method === "lambert") {
      gl.uniform1i(u.u_mix_normals, 0);
    } else {
      const blend = new Float32Array(8);
      let viewBlend = weights.view_blend;
      if (solo >= 0) {
        blend[solo] = 1;
        viewBlend = 0;
      } else {
        for (let l = 0; l < weights.level_blend.length && l < 8; ++l) blend[l] = weights.level_blend[l];
      }
      // SPEC §8.4: the levels modulate the view light relative to their reference value; with
      // gains (SPEC §9) the vertex stage takes their logits about it instead.
      const gains = weights.gains && solo < 0;
      if (!gains) for (let l = 0; l < 8; ++l) blend[l] /= model.aer.modulation_mid;
      const floor = model.aer.tone_floor ?? 0.2, mid = model.aer.modulation_mid;
      const midShare = (mid - floor) / (1 - floor);
      gl.uniform1i(u.u_gains, gains ? 1 : 0);
      gl.uniform2f(u.u_tone, floor, Math.log(midShare / (1 - midShare)));
      gl.uniform1f(u.u_bound, weights.bound);
      gl.uniform1f(u.u_exposure, gains ? weights.exposure : 1);
      gl.uniform1f(u.u_bright_share, gains ? weights.bright_share : 0);
      gl.uniform1f(u.u_fade_edge, gains ? 0.9 : 0.7);  // weights.hpp kGrazingFade(Gains)
      const light = viewLightUniforms(model, camera, height, params);
      gl.uniform4fv(u.u_level_blend, blend);
      gl.uniform1f(u.u_view_blend, viewBlend);
      gl.uniform4fv(u.u_depth_axis, light.depthAxis);
      gl.uniform1f(u.u_face_depth, light.faceDepth);
      gl.uniform1i(u.u_mix_normals, 1);
    }
    // SPEC §11: a coloured model multiplies by its colours in this pass, one draw per texture
    // group (renderer.cpp's single pass).
    const coloured = model.coloured && options.colour !== false;
    gl.uniform1i(u.u_coloured, coloured ? 1 : 0);
    gl.uniform1i(u.u_texture, 0);
    gl.bindVertexArray(this.vao);
    gl.activeTexture(gl.TEXTURE0);
    // Each group's faces without the view light's floor, then those with it (viewFloorOrder).
    for (const g of this.groups) {
      const texture = coloured && g.texture >= 0 ? this.textures[g.texture] : null;
      gl.uniform1i(u.u_textured, texture ? 1 : 0);
      gl.bindTexture(gl.TEXTURE_2D, texture);
      for (const [first, count, floor] of [[g.first, g.plain, 0], [g.first + g.plain, g.count - g.plain, 1]]) {
        if (count === 0) continue;
        gl.uniform1i(u.u_face_floor, floor);
        gl.drawElements(gl.TRIANGLES, count, gl.UNSIGNED_INT, 4 * first);
      }
    }
    gl.bindTexture(gl.TEXTURE_2D, null);
    gl.bindVertexArray(null);
  }
}
