// Twin of shaders::FlatVS: lighting at the world centroid with the face normal.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(constant_id = 0) const bool SHADOWS = false;
layout(location = 0) in vec3 inPosition;
layout(location = 2) in vec4 inColor;
layout(location = 3) in vec2 inUv;
layout(location = 4) in vec3 inCorner0;
layout(location = 5) in vec3 inCorner1;
layout(location = 6) in vec3 inCorner2;
layout(location = 0) flat out vec4 outColor;  // C, alpha
#ifndef SOFTVK_UNTEXTURED
layout(location = 1) flat out vec3 outBase;   // B
layout(location = 2) out vec2 outUv;
#endif
void main() {
  vec3 p0 = (object.model * vec4(inCorner0, 1.0)).xyz;
  vec3 p1 = (object.model * vec4(inCorner1, 1.0)).xyz;
  vec3 p2 = (object.model * vec4(inCorner2, 1.0)).xyz;
  vec3 c = (p0 + p1 + p2) * (1.0 / 3.0);
  vec3 n = normalizeOr(cross(p1 - p0, p2 - p0), vec3(0.0, 0.0, 1.0));
  SurfaceColors s = surfaceColors(inColor);
  vec3 base, spec;
  litColor(c, n, s, SHADOWS, base, spec);
  gl_Position = frame.viewProj * (object.model * vec4(inPosition, 1.0));
  outColor = vec4(clamp(base + spec, 0.0, 1.0), clamp(s.alpha, 0.0, 1.0));
#ifndef SOFTVK_UNTEXTURED
  outBase = clamp(base, 0.0, 1.0);
  outUv = inUv;
#endif
}
