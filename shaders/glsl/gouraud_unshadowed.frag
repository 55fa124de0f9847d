// Twin of shaders::GouraudFS on GouraudUnshadowedVaryings.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(location = 0) in vec3 inColor;
layout(location = 1) in vec3 inBase;
layout(location = 2) in vec2 inUv;
layout(location = 3) in float inAlpha;
layout(location = 0) out vec4 outColor;
void main() { outColor = shadedColor(inColor, inBase, inAlpha, inUv); }
