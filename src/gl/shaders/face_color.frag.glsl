#version 450 core
// Debug views of the viewer (Renderer::drawFaceColorsTo): a colour per face, e.g. one level's
// baked shading alone, or patches and smooth regions in colours. The Bake's own index buffer is
// drawn, so gl_PrimitiveID is the face id. I = albedo * colour * mix(1, V, u_shade_mix) with the
// headlight V = max(0, n . v) of lambert.frag.glsl, so shape stays readable under flat colours.
// Uniforms:
uniform vec4 u_eye;          // the camera, homogeneous: (eye, 1) perspective, (toward it, 0) ortho
uniform vec3 u_albedo;       // linear RGB
uniform float u_shade_mix;   // 0: the colour as it is; 1: the colour times the headlight
// Buffers:
layout(std430, binding = 0) readonly buffer FaceColors {
  uint face_color[];         // faces: RGBA8, R in the low byte (unpackUnorm4x8); alpha unused
};

in vec3 v_position;
in vec3 v_normal;
layout(location = 0) out vec4 o_color;

void main() {
  vec3 n = normalize(v_normal);
  vec3 v = normalize(u_eye.xyz - v_position * u_eye.w);
  vec3 c = unpackUnorm4x8(face_color[gl_PrimitiveID]).rgb;
  o_color = vec4(u_albedo * c * mix(1.0, max(0.0, dot(n, v)), u_shade_mix), 1.0);
}
