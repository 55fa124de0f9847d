// Twin of shaders::FlatFS (constant and flat shading).
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(location = 0) flat in vec4 inColor;
#ifndef SOFTVK_UNTEXTURED
layout(location = 1) flat in vec3 inBase;
layout(location = 2) in vec2 inUv;
#endif
layout(location = 0) out vec4 outColor;
#ifdef SOFTVK_UNTEXTURED
void main() { outColor = clampColor(inColor.rgb, inColor.w); }
#else
void main() { outColor = shadedColor(inColor.rgb, inBase, inColor.w, inUv); }
#endif
