// Twin of shaders::GouraudFS on GouraudVaryings (frames with a shadowing light).
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(constant_id = 0) const bool SHADOWS = false;
layout(location = 0) in vec3 inBase;
#ifndef SOFTVK_UNTEXTURED
layout(location = 1) in vec3 inSpecular;
#endif
layout(location = 2) in vec3 inDiffuse[8];
#ifndef SOFTVK_UNTEXTURED
layout(location = 10) in vec3 inSpecularDirect[8];
#endif
layout(location = 18) in vec3 inPosition;
#ifndef SOFTVK_UNTEXTURED
layout(location = 19) in vec2 inUv;
#endif
layout(location = 20) in float inAlpha;
layout(location = 0) out vec4 outColor;
void main() {
  bool textured = anyTextureStage();
  vec3 base = inBase;
#ifdef SOFTVK_UNTEXTURED
  vec3 specular = vec3(0.0);
#else
  vec3 specular = textured ? inSpecular : vec3(0.0);
#endif
  for (uint i = 0u; i < LIGHT_COUNT; ++i) {
    if (!castsShadows(i)) continue;
    float vis = SHADOWS ? shadowVisibility(i, inPosition) : 1.0;
    base += inDiffuse[i] * vis;
#ifndef SOFTVK_UNTEXTURED
    if (textured) specular += inSpecularDirect[i] * vis;
#endif
  }
  outColor = shadedColor(clamp(base + specular, 0.0, 1.0), clamp(base, 0.0, 1.0), inAlpha, TEXCOORD);
}
