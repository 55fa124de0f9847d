// Twin of shaders::UnlitFS.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec4 inColor;
layout(location = 3) in vec2 inUv;
layout(location = 0) out vec4 outColor;
void main() {
  SurfaceColors s = surfaceColors(inColor);
  vec4 c = applyTextures(s.diffuse, s.alpha, inUv);
  outColor = clampColor(c.rgb, c.w);
}
