// Lean calibration pair (bench/README: softvk bench's second lavapipe
// figure): the position only, and the material's colour for the constant
// pair. No loop, no output the fragment stage does not read.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"  // the uniform blocks
layout(location = 0) in vec3 inPosition;
layout(location = 0) flat out vec4 outColor;
void main() {
  gl_Position = frame.viewProj * (object.model * vec4(inPosition, 1.0));
  outColor = clamp(vec4(object.diffuse.rgb, object.diffuse.w), 0.0, 1.0);
}
