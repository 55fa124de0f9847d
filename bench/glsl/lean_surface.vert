// Lean calibration pairs: world position and normal for per-pixel lighting.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"  // the uniform blocks
layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 0) out vec3 outPosition;
layout(location = 1) out vec3 outNormal;
void main() {
  vec4 world = object.model * vec4(inPosition, 1.0);
  gl_Position = frame.viewProj * world;
  outPosition = world.xyz;
  outNormal = (object.normalMatrix * vec4(inNormal, 0.0)).xyz;
}
