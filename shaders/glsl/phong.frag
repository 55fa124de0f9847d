// Twin of shaders::PhongFS.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "surface_normal.glsl"
layout(constant_id = 0) const bool SHADOWS = false;
layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
#ifndef SOFTVK_NO_VERTEX_COLORS
layout(location = 2) in vec4 inColor;
#endif
#ifndef SOFTVK_UNTEXTURED
layout(location = 3) in vec2 inUv;
#endif
layout(location = 0) out vec4 outColor;
void main() {
  SurfaceColors s = surfaceColors(VERTEX_COLOR);
  vec3 base, spec;
  litColor(inPosition, shadingNormal(inPosition, inNormal), s, SHADOWS, base, spec);
  outColor = shadedColor(clamp(base + spec, 0.0, 1.0), clamp(base, 0.0, 1.0), s.alpha, TEXCOORD);
}
