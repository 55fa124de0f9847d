// Shared by the GLSL twins: the uniform blocks (std140, the same bytes as
// shaders/lighting.hpp) and the lighting model, with the same arithmetic as
// the C++ functors (docs/shading.md). Included by the .vert/.frag files.

const uint kMaxLights = 8u;

// Mutation testing (softvk/pipeline/mutation.hpp): the planted bug a
// -DSOFTVK_MUTANTS build switches on; always 0 otherwise.
#ifdef SOFTVK_MUTANTS
layout(constant_id = 1) const int MUTANT = 0;
#else
const int MUTANT = 0;
#endif
const int kMutantCelEdgeThreshold = 6, kMutantGouraudClampLate = 7;

// What the executor specializes each pipeline to: the values of the
// uniforms they stand for, in the frame and in the object the pipeline
// draws (conformance/src/lavapipe.cpp, Specialization). The light loops
// then unroll to the lights the frame has, branches on settings the object
// does not use fold away, and the varyings no stage reads are removed.
layout(constant_id = 2) const uint LIGHT_COUNT = 0u;       // frame.params.x (at most kMaxLights)
layout(constant_id = 3) const uint SHADOW_LIGHTS = 0u;     // bit i: lights[i].attenuation.w != 0
layout(constant_id = 4) const bool VERTEX_COLORS = false;  // object.params.x != 0
layout(constant_id = 5) const int STAGE0_MODE = 0;         // object.params.y
layout(constant_id = 6) const int STAGE1_MODE = 0;         // object.params.z
layout(constant_id = 7) const bool UNLIT = false;          // object.params.w != 0

bool castsShadows(uint i) { return ((SHADOW_LIGHTS >> i) & 1u) != 0u; }

// Compile-time variants (conformance/CMakeLists.txt builds every twin three
// ways, named "phong.frag", "phong.frag+u", "phong.frag+uc"): +u defines
// SOFTVK_UNTEXTURED, which leaves out the varyings only texture stages read;
// +uc also SOFTVK_NO_VERTEX_COLORS, which leaves out the vertex colour. A
// varying the fragment stage declares costs lavapipe its set-up and
// interpolation even when no code reads it, which specialization constants
// cannot remove. VERTEX_COLOR and TEXCOORD stand for the varyings in the
// fragment stages.
#ifdef SOFTVK_NO_VERTEX_COLORS
#define VERTEX_COLOR vec4(1.0)
#else
#define VERTEX_COLOR inColor
#endif
#ifdef SOFTVK_UNTEXTURED
#define TEXCOORD vec2(0.0)
#else
#define TEXCOORD inUv
#endif

struct LightData {
  vec4 position;     // xyz
  vec4 color;        // rgb
  vec4 attenuation;  // a0, a1, a2; w: casts shadows
  mat4 shadowViewProj;
};

layout(std140, set = 0, binding = 0) uniform FrameUniforms {
  mat4 viewProj;
  vec4 eye;
  vec4 ambient;
  vec4 params;  // x: light count, y: PCF
  LightData lights[kMaxLights];
} frame;

layout(set = 0, binding = 1) uniform sampler2DShadow shadowMaps[kMaxLights];

layout(std140, set = 1, binding = 0) uniform ObjectUniforms {
  mat4 model;
  mat4 normalMatrix;
  vec4 emission;  // w: the constant pair's point size (0: 1 pixel)
  vec4 ambientColor;
  vec4 diffuse;   // w: alpha
  vec4 specular;  // w: shininess
  vec4 params;    // x: vertex colours, y/z: texture stage modes, w: unlit
} object;

layout(set = 1, binding = 1) uniform sampler2D stage0;
layout(set = 1, binding = 2) uniform sampler2D stage1;

// normalize_or: a / |a|, or the fallback for a zero vector (as 1/sqrt, not inversesqrt).
vec3 normalizeOr(vec3 a, vec3 fallback) {
  float len2 = dot(a, a);
  bool ok = len2 > 0.0;
  float inv = 1.0 / sqrt(ok ? len2 : 1.0);
  return ok ? a * inv : fallback;
}

vec3 transformNormal(vec3 n) { return (object.normalMatrix * vec4(n, 0.0)).xyz; }

struct SurfaceColors {
  vec3 emission, ambient, diffuse, specular;
  float alpha, shininess;
};

SurfaceColors surfaceColors(vec4 vertexColor) {
  SurfaceColors s;
  s.emission = object.emission.rgb;
  s.ambient = object.ambientColor.rgb;
  s.diffuse = object.diffuse.rgb;
  s.specular = object.specular.rgb;
  s.alpha = object.diffuse.w;
  s.shininess = object.specular.w;
#ifndef SOFTVK_NO_VERTEX_COLORS
  if (VERTEX_COLORS) {
    s.ambient = s.ambient * vertexColor.rgb;
    s.diffuse = s.diffuse * vertexColor.rgb;
    s.alpha = s.alpha * vertexColor.w;
  }
#endif
  return s;
}

// att·Ci∘(Cd·max(N·L,0)) and att·Ci∘(Cs·max(R·V,0)^ns).
void lightTerm(uint i, vec3 P, vec3 N, vec3 V, SurfaceColors s, out vec3 diffuseTerm, out vec3 specularTerm) {
  LightData light = frame.lights[i];
  vec3 toLight = light.position.xyz - P;
  float d = sqrt(dot(toLight, toLight));
  vec3 L = normalizeOr(toLight, N);
  float den = light.attenuation.x + light.attenuation.y * d + light.attenuation.z * d * d;
  float att = den > 0.0 ? 1.0 / den : 0.0;
  float nl = dot(N, L);
  float diff = max(nl, 0.0);
  vec3 R = N * (2.0 * nl) - L;
  float rv = dot(R, V);
  float spec = rv > 0.0 ? pow(rv, s.shininess) : 0.0;
  vec3 c = light.color.rgb * att;
  diffuseTerm = c * s.diffuse * diff;
  specularTerm = c * s.specular * spec;
}

float shadowVisibility(uint i, vec3 P) {
  LightData light = frame.lights[i];
  if (!castsShadows(i)) return 1.0;
  vec4 q = light.shadowViewProj * vec4(P, 1.0);
  bool inFront = q.w > 0.0;
  float w = inFront ? q.w : 1.0;
  vec3 ndc = vec3(q.x / w, q.y / w, q.z / w);
  vec2 uv = vec2(ndc.x * 0.5 + 0.5, ndc.y * 0.5 + 0.5);
  bool inside = inFront && uv.x >= 0.0 && uv.x <= 1.0 && uv.y >= 0.0 && uv.y <= 1.0;
  float vis = texture(shadowMaps[i], vec3(uv, ndc.z));
  return inside ? vis : 1.0;
}

void litColor(vec3 P, vec3 N, SurfaceColors s, bool shadows, out vec3 base, out vec3 specularSum) {
  vec3 V = normalizeOr(frame.eye.xyz - P, N);
  base = s.emission + s.ambient * frame.ambient.rgb;
  specularSum = vec3(0.0);
  for (uint i = 0u; i < LIGHT_COUNT; ++i) {
    vec3 dt, st;
    lightTerm(i, P, N, V, s, dt, st);
    float vis = shadows ? shadowVisibility(i, P) : 1.0;
    base += dt * vis;
    specularSum += st * vis;
  }
}

// Texture stages (shading.md §6); mesh coordinates have a bottom-left
// origin. Every stage multiplies alpha by the texel's; on an unlit object
// (UNLIT) the first stage gives B = T.
#ifdef SOFTVK_UNTEXTURED
bool anyTextureStage() { return false; }
#else
bool anyTextureStage() { return STAGE0_MODE != 0 || STAGE1_MODE != 0; }
#endif

vec4 applyTextures(vec3 base, float alpha, vec2 uv) {
  vec2 st = vec2(uv.x, 1.0 - uv.y);
  bool first = UNLIT;
  for (int stage = 0; stage < 2; ++stage) {
    int mode = stage == 0 ? STAGE0_MODE : STAGE1_MODE;
    if (mode == 0) continue;
    if (first) mode = 1;
    first = false;
    vec4 t = stage == 0 ? texture(stage0, st) : texture(stage1, st);
    if (mode == 1) base = t.rgb;
    else if (mode == 2) base = base * t.rgb;
    else if (mode == 3) base = base + t.rgb;
    else if (mode == 4) base = base + (t.rgb - base) * t.w;
    alpha = alpha * t.w;
  }
  return vec4(base, alpha);
}

vec4 clampColor(vec3 c, float alpha) { return vec4(clamp(c, 0.0, 1.0), clamp(alpha, 0.0, 1.0)); }

// The fragment's colour from C = clamp(base + specular) and B = clamp(base)
// (shading.md §2): clamp(stages(B) + (C - B)) with stages on, else C.
vec4 shadedColor(vec3 color, vec3 base, float alpha, vec2 uv) {
  if (!anyTextureStage()) return clampColor(color, alpha);
  vec4 b = applyTextures(base, alpha, uv);
  return clamp(vec4(b.rgb + (color - base), b.w), 0.0, 1.0);
}
