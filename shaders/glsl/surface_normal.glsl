// shadingNormal of shaders/shading.hpp: the interpolated normal, or the face
// normal from position derivatives, facing the eye.
vec3 shadingNormal(vec3 position, vec3 normal) {
  vec3 face0 = normalizeOr(cross(dFdxCoarse(position), dFdyCoarse(position)), vec3(0.0, 0.0, 1.0));
  vec3 toEye = frame.eye.xyz - position;
  vec3 face = dot(face0, toEye) < 0.0 ? -face0 : face0;
  return normalizeOr(normal, face);
}
