// Twin of shaders::UnlitFS.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
// (surface.vert's position and normal: not read, so not declared either)
#ifndef SOFTVK_NO_VERTEX_COLORS
layout(location = 2) in vec4 inColor;
#endif
#ifndef SOFTVK_UNTEXTURED
layout(location = 3) in vec2 inUv;
#endif
layout(location = 0) out vec4 outColor;
void main() {
  SurfaceColors s = surfaceColors(VERTEX_COLOR);
  outColor = shadedColor(clamp(s.diffuse + vec3(0.0), 0.0, 1.0), clamp(s.diffuse, 0.0, 1.0), s.alpha, TEXCOORD);
}
