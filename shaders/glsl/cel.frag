// Twin of shaders::CelFS: bands, highlight and edges; texture stages on the banded B.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "surface_normal.glsl"
layout(constant_id = 0) const bool SHADOWS = false;
layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
#ifndef SOFTVK_NO_VERTEX_COLORS
layout(location = 2) in vec4 inColor;
#endif
#ifndef SOFTVK_UNTEXTURED
layout(location = 3) in vec2 inUv;
#endif
layout(location = 0) out vec4 outColor;
void main() {
  SurfaceColors s = surfaceColors(VERTEX_COLOR);
  vec3 N = shadingNormal(inPosition, inNormal);
  vec3 V = normalizeOr(frame.eye.xyz - inPosition, N);
  vec3 base = vec3(0.0), specular = vec3(0.0);
  for (uint i = 0u; i < LIGHT_COUNT; ++i) {
    LightData light = frame.lights[i];
    vec3 L = normalizeOr(light.position.xyz - inPosition, N);
    float dif = max(dot(N, L), 0.0);
    float difBand = dif < 0.5 ? 0.3 : 0.7;
    vec3 R = N * (2.0 * dot(N, L)) - L;
    float rv = dot(R, V);
    float spec = (dif <= 0.0 || rv <= 0.0) ? 0.0 : pow(rv, s.shininess);
    float specBand = spec < 0.7 ? 0.0 : 1.0;
    float vis = SHADOWS ? shadowVisibility(i, inPosition) : 1.0;
    base += light.color.rgb * s.diffuse * difBand * vis;
    specular += light.color.rgb * s.specular * specBand * vis;
  }
  float edge = max(dot(V, N), 0.0) < (MUTANT == kMutantCelEdgeThreshold ? 0.25 : 0.3) ? 0.0 : 1.0;
  outColor = shadedColor(clamp(base * edge + specular * edge, 0.0, 1.0), clamp(base * edge, 0.0, 1.0), s.alpha, TEXCOORD);
}
