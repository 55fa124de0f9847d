// Twin of shaders::GouraudVS: per-vertex lighting, shadowing lights apart.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec4 inColor;
layout(location = 3) in vec2 inUv;
layout(location = 0) out vec3 outBase;
layout(location = 1) out vec3 outSpecular;
layout(location = 2) out vec3 outDirect[8];
layout(location = 10) out vec3 outPosition;
layout(location = 11) out vec2 outUv;
layout(location = 12) out float outAlpha;
void main() {
  vec4 world = object.model * vec4(inPosition, 1.0);
  vec3 P = world.xyz;
  vec3 N = normalizeOr(transformNormal(inNormal), vec3(0.0, 0.0, 1.0));
  SurfaceColors s = surfaceColors(inColor);
  vec3 V = normalizeOr(frame.eye.xyz - P, N);
  outBase = s.emission + s.ambient * frame.ambient.rgb;
  outSpecular = vec3(0.0);
  for (uint i = 0u; i < kMaxLights; ++i) outDirect[i] = vec3(0.0);
  uint count = uint(frame.params.x);
  for (uint i = 0u; i < count && i < kMaxLights; ++i) {
    vec3 dt, st;
    lightTerm(i, P, N, V, s, dt, st);
    if (frame.lights[i].attenuation.w != 0.0) {
      outDirect[i] = dt + st;
    } else {
      outBase += dt;
      outSpecular += st;
    }
  }
  gl_Position = frame.viewProj * world;
  outPosition = P;
  outUv = inUv;
  outAlpha = s.alpha;
}
