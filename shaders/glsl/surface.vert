// Twin of shaders::SurfaceVS.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec4 inColor;
layout(location = 3) in vec2 inUv;
layout(location = 0) out vec3 outPosition;
layout(location = 1) out vec3 outNormal;
#ifndef SOFTVK_NO_VERTEX_COLORS
layout(location = 2) out vec4 outColor;
#endif
#ifndef SOFTVK_UNTEXTURED
layout(location = 3) out vec2 outUv;
#endif
void main() {
  vec4 world = object.model * vec4(inPosition, 1.0);
  gl_Position = frame.viewProj * world;
  outPosition = world.xyz;
  outNormal = normalizeOr(transformNormal(inNormal), vec3(0.0, 0.0, 1.0));
#ifndef SOFTVK_NO_VERTEX_COLORS
  outColor = inColor;
#endif
#ifndef SOFTVK_UNTEXTURED
  outUv = inUv;
#endif
}
