// Twin of shaders::GouraudFS.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(constant_id = 0) const bool SHADOWS = false;
layout(location = 0) in vec3 inBase;
layout(location = 1) in vec3 inSpecular;
layout(location = 2) in vec3 inDirect[8];
layout(location = 10) in vec3 inPosition;
layout(location = 11) in vec2 inUv;
layout(location = 12) in float inAlpha;
layout(location = 0) out vec4 outColor;
void main() {
  vec3 sum = inBase + inSpecular;
  uint count = uint(frame.params.x);
  for (uint i = 0u; i < count && i < kMaxLights; ++i) {
    if (frame.lights[i].attenuation.w == 0.0) continue;
    float vis = SHADOWS ? shadowVisibility(i, inPosition) : 1.0;
    sum += inDirect[i] * vis;
  }
  vec4 c = applyTextures(clamp(sum, 0.0, 1.0), inAlpha, inUv);
  outColor = clampColor(c.rgb, c.w);
}
