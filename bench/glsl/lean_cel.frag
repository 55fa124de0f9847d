// Lean calibration pair: cel shading with one light, no shadow, no texture
// (docs/shading.md §3: two diffuse bands, one specular band, the edge).
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"  // the uniform blocks
layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 0) out vec4 outColor;
void main() {
  vec3 N = normalize(inNormal);
  vec3 V = normalize(frame.eye.xyz - inPosition);
  vec3 L = normalize(frame.lights[0].position.xyz - inPosition);
  float nl = dot(N, L);
  float rv = dot(N * (2.0 * nl) - L, V);
  float spec = (nl <= 0.0 || rv <= 0.0) ? 0.0 : pow(rv, object.specular.w);
  vec3 c = frame.lights[0].color.rgb;
  vec3 base = c * object.diffuse.rgb * (nl < 0.5 ? 0.3 : 0.7);
  vec3 specular = spec < 0.7 ? vec3(0.0) : c * object.specular.rgb;
  float edge = max(dot(V, N), 0.0) < 0.3 ? 0.0 : 1.0;
  outColor = vec4(clamp((base + specular) * edge, 0.0, 1.0), clamp(object.diffuse.w, 0.0, 1.0));
}
