// Lean calibration pair: flat shading with one light, lit at the world
// centroid with the face normal (the corners the plan gives each
// triangle's provoking vertex).
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"  // the uniform blocks
#include "lean_light.glsl"
layout(location = 0) in vec3 inPosition;
layout(location = 4) in vec3 inCorner0;
layout(location = 5) in vec3 inCorner1;
layout(location = 6) in vec3 inCorner2;
layout(location = 0) flat out vec4 outColor;
void main() {
  vec3 p0 = (object.model * vec4(inCorner0, 1.0)).xyz;
  vec3 p1 = (object.model * vec4(inCorner1, 1.0)).xyz;
  vec3 p2 = (object.model * vec4(inCorner2, 1.0)).xyz;
  vec3 base;
  vec3 spec = lean_light0((p0 + p1 + p2) * (1.0 / 3.0), normalize(cross(p1 - p0, p2 - p0)), base);
  outColor = vec4(clamp(base + spec, 0.0, 1.0), clamp(object.diffuse.w, 0.0, 1.0));
  gl_Position = frame.viewProj * (object.model * vec4(inPosition, 1.0));
}
