// Twin of shaders::GouraudVS (frames with a shadowing light): per-vertex
// lighting, the shadowing lights' terms apart and unclamped; textured, their
// diffuse and specular parts apart too.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec4 inColor;
layout(location = 3) in vec2 inUv;
layout(location = 0) out vec3 outBase;
#ifndef SOFTVK_UNTEXTURED
layout(location = 1) out vec3 outSpecular;
#endif
layout(location = 2) out vec3 outDiffuse[8];
#ifndef SOFTVK_UNTEXTURED
layout(location = 10) out vec3 outSpecularDirect[8];
#endif
layout(location = 18) out vec3 outPosition;
#ifndef SOFTVK_UNTEXTURED
layout(location = 19) out vec2 outUv;
#endif
layout(location = 20) out float outAlpha;
void main() {
  vec4 world = object.model * vec4(inPosition, 1.0);
  vec3 P = world.xyz;
  vec3 N = normalizeOr(transformNormal(inNormal), vec3(0.0, 0.0, 1.0));
  SurfaceColors s = surfaceColors(inColor);
  vec3 V = normalizeOr(frame.eye.xyz - P, N);
  bool textured = anyTextureStage();
  vec3 base = s.emission + s.ambient * frame.ambient.rgb;
  vec3 specular = vec3(0.0);
  for (uint i = 0u; i < kMaxLights; ++i) {
    outDiffuse[i] = vec3(0.0);
#ifndef SOFTVK_UNTEXTURED
    outSpecularDirect[i] = vec3(0.0);
#endif
  }
  for (uint i = 0u; i < LIGHT_COUNT; ++i) {
    vec3 dt, st;
    lightTerm(i, P, N, V, s, dt, st);
    if (castsShadows(i)) {
#ifndef SOFTVK_UNTEXTURED
      if (textured) {
        outDiffuse[i] = dt;
        outSpecularDirect[i] = st;
        continue;
      }
#endif
      outDiffuse[i] = dt + st;
    } else {
      base += dt;
      specular += st;
    }
  }
  outBase = textured ? base : base + specular;
#ifndef SOFTVK_UNTEXTURED
  outSpecular = textured ? specular : vec3(0.0);
#endif
  gl_Position = frame.viewProj * world;
  outPosition = P;
#ifndef SOFTVK_UNTEXTURED
  outUv = inUv;
#endif
  outAlpha = s.alpha;
}
