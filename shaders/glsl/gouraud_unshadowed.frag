// Twin of shaders::GouraudFS on GouraudUnshadowedVaryings.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(location = 0) in vec4 inColor;  // C, alpha
#ifndef SOFTVK_UNTEXTURED
layout(location = 1) in vec3 inBase;
layout(location = 2) in vec2 inUv;
#endif
layout(location = 0) out vec4 outColor;
#ifdef SOFTVK_UNTEXTURED
void main() { outColor = clampColor(inColor.rgb, inColor.a); }
#else
void main() { outColor = shadedColor(inColor.rgb, inBase, inColor.a, inUv); }
#endif
