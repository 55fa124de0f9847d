// Lean calibration pair: Phong with one light, no shadow, no texture.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"  // the uniform blocks
#include "lean_light.glsl"
layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 0) out vec4 outColor;
void main() {
  vec3 base;
  vec3 spec = lean_light0(inPosition, normalize(inNormal), base);
  outColor = vec4(clamp(base + spec, 0.0, 1.0), clamp(object.diffuse.w, 0.0, 1.0));
}
