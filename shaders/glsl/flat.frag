// Twin of shaders::FlatFS (constant and flat shading).
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(location = 0) flat in vec4 inColor;
layout(location = 1) flat in vec3 inBase;
layout(location = 2) in vec2 inUv;
layout(location = 0) out vec4 outColor;
void main() { outColor = shadedColor(inColor.rgb, inBase, inColor.w, inUv); }
