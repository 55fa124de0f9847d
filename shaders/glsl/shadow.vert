// Twin of shaders::ShadowVS: depth from the light (its view-projection in push constants).
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(push_constant) uniform Push { mat4 lightViewProj; } push;
layout(location = 0) in vec3 inPosition;
void main() { gl_Position = push.lightViewProj * (object.model * vec4(inPosition, 1.0)); }
