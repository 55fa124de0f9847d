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
  outColor = shadedColor(clamp(s.diffuse + vec3(0.0), 0.0, 1.0), clamp(s.diffuse, 0.0, 1.0), s.alpha, inUv);
}
