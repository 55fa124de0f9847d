// Twin of shaders::GouraudFS on GouraudVaryings (frames with a shadowing light).
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(constant_id = 0) const bool SHADOWS = false;
layout(location = 0) in vec3 inBase;
layout(location = 1) in vec3 inSpecular;
layout(location = 2) in vec3 inDiffuse[8];
layout(location = 10) in vec3 inSpecularDirect[8];
layout(location = 18) in vec3 inPosition;
layout(location = 19) in vec2 inUv;
layout(location = 20) in float inAlpha;
layout(location = 0) out vec4 outColor;
void main() {
  bool textured = anyTextureStage();
  vec3 base = inBase;
  vec3 specular = textured ? inSpecular : vec3(0.0);
  uint count = uint(frame.params.x);
  for (uint i = 0u; i < count && i < kMaxLights; ++i) {
    if (frame.lights[i].attenuation.w == 0.0) continue;
    float vis = SHADOWS ? shadowVisibility(i, inPosition) : 1.0;
    base += inDiffuse[i] * vis;
    if (textured) specular += inSpecularDirect[i] * vis;
  }
  outColor = shadedColor(clamp(base + specular, 0.0, 1.0), clamp(base, 0.0, 1.0), inAlpha, inUv);
}
