// Twin of shaders::GouraudUnshadowedVS (frames without a shadowing light):
// each vertex's C and B, clamped there, interpolated.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec4 inColor;
layout(location = 3) in vec2 inUv;
layout(location = 0) out vec4 outColor;  // C, alpha (one varying: lavapipe sets each up apart)
#ifndef SOFTVK_UNTEXTURED
layout(location = 1) out vec3 outBase;
layout(location = 2) out vec2 outUv;
#endif
void main() {
  vec4 world = object.model * vec4(inPosition, 1.0);
  vec3 P = world.xyz;
  vec3 N = normalizeOr(transformNormal(inNormal), vec3(0.0, 0.0, 1.0));
  SurfaceColors s = surfaceColors(inColor);
  vec3 V = normalizeOr(frame.eye.xyz - P, N);
  vec3 base = s.emission + s.ambient * frame.ambient.rgb;
  vec3 specular = vec3(0.0);
  for (uint i = 0u; i < LIGHT_COUNT; ++i) {
    vec3 dt, st;
    lightTerm(i, P, N, V, s, dt, st);
    base += dt;
    specular += st;
  }
  bool late = MUTANT == kMutantGouraudClampLate;
  outColor = vec4(late ? base + specular : clamp(base + specular, 0.0, 1.0), s.alpha);
#ifndef SOFTVK_UNTEXTURED
  outBase = late ? base : clamp(base, 0.0, 1.0);
#endif
  gl_Position = frame.viewProj * world;
#ifndef SOFTVK_UNTEXTURED
  outUv = inUv;
#endif
}
