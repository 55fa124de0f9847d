// Lean calibration pairs: light 0 of the frame (docs/shading.md §2), written
// out for one light, with GLSL's own normalize.
vec3 lean_light0(vec3 P, vec3 N, out vec3 base) {
  vec3 V = normalize(frame.eye.xyz - P);
  vec3 toLight = frame.lights[0].position.xyz - P;
  float d = length(toLight);
  vec3 L = toLight / d;
  vec3 a = frame.lights[0].attenuation.xyz;
  vec3 c = frame.lights[0].color.rgb / (a.x + a.y * d + a.z * d * d);
  float nl = dot(N, L);
  float rv = dot(N * (2.0 * nl) - L, V);
  float spec = rv > 0.0 ? pow(rv, object.specular.w) : 0.0;
  base = object.emission.rgb + object.ambientColor.rgb * frame.ambient.rgb + c * object.diffuse.rgb * max(nl, 0.0);
  return c * object.specular.rgb * spec;
}
