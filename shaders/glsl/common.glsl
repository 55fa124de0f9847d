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
  if (object.params.x != 0.0) {
    s.ambient = s.ambient * vertexColor.rgb;
    s.diffuse = s.diffuse * vertexColor.rgb;
    s.alpha = s.alpha * vertexColor.w;
  }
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
  if (light.attenuation.w == 0.0) return 1.0;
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
  uint count = uint(frame.params.x);
  for (uint i = 0u; i < count && i < kMaxLights; ++i) {
    vec3 dt, st;
    lightTerm(i, P, N, V, s, dt, st);
    float vis = shadows ? shadowVisibility(i, P) : 1.0;
    base += dt * vis;
    specularSum += st * vis;
  }
}

// Texture stages (shading.md §6); mesh coordinates have a bottom-left
// origin. Every stage multiplies alpha by the texel's; on an unlit object
// (params.w) the first stage gives B = T.
bool anyTextureStage() { return object.params.y != 0.0 || object.params.z != 0.0; }

vec4 applyTextures(vec3 base, float alpha, vec2 uv) {
  vec2 st = vec2(uv.x, 1.0 - uv.y);
  bool first = object.params.w != 0.0;
  for (int stage = 0; stage < 2; ++stage) {
    int mode = int(stage == 0 ? object.params.y : object.params.z);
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
