// Twin of shaders::ConstantVS.
#version 450
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(location = 0) in vec3 inPosition;
layout(location = 2) in vec4 inColor;
layout(location = 3) in vec2 inUv;
layout(location = 0) flat out vec4 outColor;
#ifndef SOFTVK_UNTEXTURED
layout(location = 1) flat out vec3 outBase;
layout(location = 2) out vec2 outUv;
#endif
void main() {
  SurfaceColors s = surfaceColors(inColor);
  gl_Position = frame.viewProj * (object.model * vec4(inPosition, 1.0));
  outColor = vec4(clamp(s.diffuse + vec3(0.0), 0.0, 1.0), clamp(s.alpha, 0.0, 1.0));
#ifndef SOFTVK_UNTEXTURED
  outBase = clamp(s.diffuse, 0.0, 1.0);
  outUv = inUv;
#endif
  gl_PointSize = object.emission.w > 0.0 ? object.emission.w : 1.0;  // as ConstantVS
}
