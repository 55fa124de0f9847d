// Lean calibration pair: Phong with one light that casts shadows (shadow
// map 0, as the frame's twin samples it), no texture.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"  // the uniform blocks
#include "lean_light.glsl"
layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 0) out vec4 outColor;
void main() {
  vec4 q = frame.lights[0].shadowViewProj * vec4(inPosition, 1.0);
  vec3 ndc = q.xyz / q.w;
  vec2 uv = ndc.xy * 0.5 + 0.5;
  bool inside = q.w > 0.0 && all(greaterThanEqual(uv, vec2(0.0))) && all(lessThanEqual(uv, vec2(1.0)));
  float vis = inside ? texture(shadowMaps[0], vec3(uv, ndc.z)) : 1.0;
  vec3 base;
  vec3 spec = lean_light0(inPosition, normalize(inNormal), base);
  vec3 ambient = object.emission.rgb + object.ambientColor.rgb * frame.ambient.rgb;
  base = ambient + (base - ambient) * vis;
  outColor = vec4(clamp(base + spec * vis, 0.0, 1.0), clamp(object.diffuse.w, 0.0, 1.0));
}
