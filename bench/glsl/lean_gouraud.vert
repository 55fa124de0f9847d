// Lean calibration pair: Gouraud with one light, no shadow, no texture.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"  // the uniform blocks
#include "lean_light.glsl"
layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 0) out vec4 outColor;
void main() {
  vec4 world = object.model * vec4(inPosition, 1.0);
  vec3 N = normalize((object.normalMatrix * vec4(inNormal, 0.0)).xyz);
  vec3 base;
  vec3 spec = lean_light0(world.xyz, N, base);
  outColor = clamp(vec4(base + spec, object.diffuse.w), 0.0, 1.0);
  gl_Position = frame.viewProj * world;
}
