// Number-type-generic math for shaders and fixed-function stages.
//
// Shaders are written once over a number type T and run on:
//   - float            one invocation (unit tests, the vertex stage),
//   - double           the accuracy reference,
//   - Lanes<float, 4>  one 2x2 quad of fragments (lane order TL, TR, BL, BR),
//   - Lanes<float, 8>  two quads side by side (QuadPair: lanes 0-3 one quad,
//                      4-7 the other), which is what the rasterizer feeds the
//                      fragment stage: one 256-bit register per value.
// Branches on per-lane values are written with select(mask, a, b), exactly as
// GPU code is: a comparison of T yields Mask<T> (bool for scalars).
// Vectors act as column vectors; Mat4 is column-major like GLSL.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

#if defined(__AVX__)
#include <immintrin.h>
#endif

namespace softvk {

// ---------------------------------------------------------------- lanes ----
// Lanes and masks are GCC vector types, so every lane-wise operation is one
// SIMD instruction (a quad's float lanes fill one 128-bit register) instead
// of four scalar ones that the compiler may or may not put back together.
// IEEE arithmetic is the same per lane either way (and -ffp-contract=off
// keeps products and sums unfused), so the results do not change.

namespace detail {
// The GCC vector type of N values of E (E must be a template parameter
// where the attribute is applied, or GCC drops it).
template <class E, int N> struct VectorOf { typedef E type __attribute__((vector_size(sizeof(E) * N))); };
}  // namespace detail

// N lane flags, each all ones (true) or zero, as SIMD compares produce them.
template <int N>
struct LaneMask {
  using Vector = typename detail::VectorOf<int32_t, N>::type;
  Vector m{};
  constexpr bool operator[](int i) const { return m[i] != 0; }
  constexpr void set(int i, bool b) { m[i] = b ? -1 : 0; }
  friend constexpr LaneMask operator&&(LaneMask a, LaneMask b) { a.m &= b.m; return a; }
  friend constexpr LaneMask operator||(LaneMask a, LaneMask b) { a.m |= b.m; return a; }
  friend constexpr LaneMask operator!(LaneMask a) { a.m = ~a.m; return a; }
};

// N values of E processed together; every operation is lane-wise.
template <class E, int N>
struct Lanes {
  static_assert(std::is_floating_point_v<E>);
  static_assert(N > 0 && (N & (N - 1)) == 0, "a power-of-two lane count (a vector type)");
  static constexpr int kWidth = N;
  using Element = E;
  using Vector = typename detail::VectorOf<E, N>::type;
  Vector v{};

  constexpr Lanes() = default;
  // NOLINTNEXTLINE: implicit broadcast, like GLSL scalars. s - 0 is s for
  // every value (-0 and NaN included) and is what GCC turns into one
  // broadcast; a per-lane loop became a chain of lane inserts for 8 lanes.
  constexpr Lanes(E s) {
    if (std::is_constant_evaluated()) {
      for (int i = 0; i < N; ++i) v[i] = s;
    } else {
      v = s - Vector{};
    }
  }

  // One lane as an assignable value (a vector element cannot be bound to a
  // reference in every compiler).
  class LaneRef {
   public:
    constexpr LaneRef(Vector& v, int i) : v_(&v), i_(i) {}
    constexpr operator E() const { return (*v_)[i_]; }  // NOLINT: reads like the lane it names
    constexpr LaneRef& operator=(E x) { (*v_)[i_] = x; return *this; }
    constexpr LaneRef& operator=(const LaneRef& o) { return *this = E(o); }
    constexpr LaneRef& operator+=(E x) { return *this = E(*this) + x; }
    constexpr LaneRef& operator-=(E x) { return *this = E(*this) - x; }
    constexpr LaneRef& operator*=(E x) { return *this = E(*this) * x; }
    constexpr LaneRef& operator/=(E x) { return *this = E(*this) / x; }
   private:
    Vector* v_;
    int i_;
  };
  constexpr LaneRef operator[](int i) { return LaneRef(v, i); }
  constexpr E operator[](int i) const { return v[i]; }

#define SOFTVK_LANE_OP(op)                                                              \
  friend constexpr Lanes operator op(Lanes a, const Lanes& b) {                          \
    a.v = a.v op b.v;                                                                   \
    return a;                                                                           \
  }                                                                                     \
  constexpr Lanes& operator op##=(const Lanes& b) { return *this = *this op b; }
  SOFTVK_LANE_OP(+)
  SOFTVK_LANE_OP(-)
  SOFTVK_LANE_OP(*)
  SOFTVK_LANE_OP(/)
#undef SOFTVK_LANE_OP
  friend constexpr Lanes operator-(Lanes a) { a.v = -a.v; return a; }

  // A compare's lanes (all ones or zero, as wide as E) as a LaneMask.
  template <class C> static constexpr LaneMask<N> toMask(C c) {
    LaneMask<N> r;
    r.m = __builtin_convertvector(c, typename LaneMask<N>::Vector);
    return r;
  }
#define SOFTVK_LANE_CMP(op)                                                             \
  friend constexpr LaneMask<N> operator op(const Lanes& a, const Lanes& b) { return toMask(a.v op b.v); }
  SOFTVK_LANE_CMP(<)
  SOFTVK_LANE_CMP(<=)
  SOFTVK_LANE_CMP(>)
  SOFTVK_LANE_CMP(>=)
  SOFTVK_LANE_CMP(==)
  SOFTVK_LANE_CMP(!=)
#undef SOFTVK_LANE_CMP
};

using Quad = Lanes<float, 4>;        // one 2x2 quad
using QuadPair = Lanes<float, 8>;    // two quads: lanes 0-3 and 4-7
using QuadD = Lanes<double, 4>;      // the same in double (reference path)

template <class T> struct is_lanes : std::false_type {};
template <class E, int N> struct is_lanes<Lanes<E, N>> : std::true_type {};
template <class T> inline constexpr bool is_lanes_v = is_lanes<T>::value;

// The mask type a comparison of T produces.
template <class T> struct mask_of { using type = bool; };
template <class E, int N> struct mask_of<Lanes<E, N>> { using type = LaneMask<N>; };
template <class T> using Mask = typename mask_of<T>::type;

// The scalar element of T (float for Quad, T itself for scalars).
template <class T> struct element_of { using type = T; };
template <class E, int N> struct element_of<Lanes<E, N>> { using type = E; };
template <class T> using Element = typename element_of<T>::type;

// ------------------------------------------------------- scalar functions ---
// One overload set for float, double and lanes, so shaders call them unqualified
// inside namespace softvk (or qualified from outside).

template <class T> requires std::is_floating_point_v<T>
constexpr T select(bool m, T a, T b) { return m ? a : b; }
template <class E, int N>
constexpr Lanes<E, N> select(const LaneMask<N>& m, const Lanes<E, N>& a, const Lanes<E, N>& b) {
  using Int = std::conditional_t<sizeof(E) == 8, int64_t, int32_t>;
  using Condition = typename detail::VectorOf<Int, N>::type;
  Lanes<E, N> r;
  r.v = __builtin_convertvector(m.m, Condition) ? a.v : b.v;
  return r;
}

namespace detail {
template <class E, int N, class F>
constexpr Lanes<E, N> map(const Lanes<E, N>& a, F f) {
  Lanes<E, N> r;
  for (int i = 0; i < N; ++i) r.v[i] = f(a.v[i]);
  return r;
}
template <class E, int N, class F>
constexpr Lanes<E, N> map2(const Lanes<E, N>& a, const Lanes<E, N>& b, F f) {
  Lanes<E, N> r;
  for (int i = 0; i < N; ++i) r.v[i] = f(a.v[i], b.v[i]);
  return r;
}
}  // namespace detail

// GLSL semantics: min/max return the non-NaN operand where one exists
// (fmin/fmax), which is what keeps NaN out of clamped results. Written out
// so they inline to minss/maxss and a NaN fix-up instead of libm calls. The
// results equal fmin/fmax for every input except a tie of +0 and -0, where
// C leaves the sign unspecified (glibc returns the second operand, GCC's
// constant folding the first): here the second operand always wins, in
// every build (tests/pipeline/math_test.cpp).
template <class T> inline T fminLike(T a, T b) { return (a < b || b != b) ? a : b; }
template <class T> inline T fmaxLike(T a, T b) { return (a > b || b != b) ? a : b; }
inline float min(float a, float b) { return fminLike(a, b); }
inline float max(float a, float b) { return fmaxLike(a, b); }
inline double min(double a, double b) { return fminLike(a, b); }
inline double max(double a, double b) { return fmaxLike(a, b); }
inline float sqrt(float a) { return std::sqrt(a); }
inline double sqrt(double a) { return std::sqrt(a); }
inline float abs(float a) { return std::fabs(a); }
inline double abs(double a) { return std::fabs(a); }
inline float floor(float a) { return std::floor(a); }
inline double floor(double a) { return std::floor(a); }
inline float pow(float a, float b) { return std::pow(a, b); }
inline double pow(double a, double b) { return std::pow(a, b); }
inline float exp2(float a) { return std::exp2(a); }
inline double exp2(double a) { return std::exp2(a); }
inline float log2(float a) { return std::log2(a); }
inline double log2(double a) { return std::log2(a); }
inline float atan2(float y, float x) { return std::atan2(y, x); }
inline double atan2(double y, double x) { return std::atan2(y, x); }
inline float asin(float a) { return std::asin(a); }
inline double asin(double a) { return std::asin(a); }

#define SOFTVK_LANE_FN1(name)                                                       \
  template <class E, int N>                                                        \
  Lanes<E, N> name(const Lanes<E, N>& a) { return detail::map(a, [](E x) { return softvk::name(x); }); }
#define SOFTVK_LANE_FN2(name)                                                       \
  template <class E, int N>                                                        \
  Lanes<E, N> name(const Lanes<E, N>& a, const Lanes<E, N>& b) {                    \
    return detail::map2(a, b, [](E x, E y) { return softvk::name(x, y); });         \
  }
SOFTVK_LANE_FN1(floor)
SOFTVK_LANE_FN2(pow)
SOFTVK_LANE_FN1(exp2)
SOFTVK_LANE_FN1(log2)
SOFTVK_LANE_FN2(atan2)
SOFTVK_LANE_FN1(asin)
#undef SOFTVK_LANE_FN1
#undef SOFTVK_LANE_FN2

// min, max and abs on lanes: the scalar definitions above, as vector
// operations. minps(a, b) is a < b ? a : b, so it is fminLike except where
// b is NaN, and one compare and blend fix those lanes; GCC drops the fix
// when b is a constant (saturate, clamp to a range: one instruction each).
// Written as the plain select, GCC emits two compares, an or and a blend
// (an and for a zero bound), which showed in the fragment profiles.
namespace detail {
template <class E, int N>
typename Lanes<E, N>::Vector hardwareMin(typename Lanes<E, N>::Vector a, typename Lanes<E, N>::Vector b) {
#if defined(__AVX__)
  if constexpr (std::is_same_v<E, float> && N == 4) return _mm_min_ps(a, b);
  if constexpr (std::is_same_v<E, float> && N == 8) return _mm256_min_ps(a, b);
  if constexpr (std::is_same_v<E, double> && N == 2) return _mm_min_pd(a, b);
  if constexpr (std::is_same_v<E, double> && N == 4) return _mm256_min_pd(a, b);
#endif
  return a < b ? a : b;
}
template <class E, int N>
typename Lanes<E, N>::Vector hardwareMax(typename Lanes<E, N>::Vector a, typename Lanes<E, N>::Vector b) {
#if defined(__AVX__)
  if constexpr (std::is_same_v<E, float> && N == 4) return _mm_max_ps(a, b);
  if constexpr (std::is_same_v<E, float> && N == 8) return _mm256_max_ps(a, b);
  if constexpr (std::is_same_v<E, double> && N == 2) return _mm_max_pd(a, b);
  if constexpr (std::is_same_v<E, double> && N == 4) return _mm256_max_pd(a, b);
#endif
  return a > b ? a : b;
}
}  // namespace detail
template <class E, int N>
Lanes<E, N> min(const Lanes<E, N>& a, const Lanes<E, N>& b) {
  Lanes<E, N> r;
  r.v = b.v != b.v ? a.v : detail::hardwareMin<E, N>(a.v, b.v);
  return r;
}
template <class E, int N>
Lanes<E, N> max(const Lanes<E, N>& a, const Lanes<E, N>& b) {
  Lanes<E, N> r;
  r.v = b.v != b.v ? a.v : detail::hardwareMax<E, N>(a.v, b.v);
  return r;
}
// pow(b, e) where m holds and 0 elsewhere, i.e. select(m, pow(b, e), T(0)),
// without calling pow for the lanes it would throw away.
template <class T> requires std::is_floating_point_v<T>
T powWhere(bool m, T b, T e) { return m ? softvk::pow(b, e) : T(0); }
template <class E, int N>
Lanes<E, N> powWhere(const LaneMask<N>& m, const Lanes<E, N>& b, const Lanes<E, N>& e) {
  Lanes<E, N> r(E(0));
  for (int i = 0; i < N; ++i) {
    if (m[i]) r.v[i] = softvk::pow(b.v[i], e.v[i]);
  }
  return r;
}

// fma(a, b, c) = a·b + c rounded once, as std::fma (one instruction with FMA).
inline float fma(float a, float b, float c) { return std::fma(a, b, c); }
inline double fma(double a, double b, double c) { return std::fma(a, b, c); }
template <class E, int N>
Lanes<E, N> fma(const Lanes<E, N>& a, const Lanes<E, N>& b, const Lanes<E, N>& c) {
  Lanes<E, N> r;
#if defined(__FMA__)
  if constexpr (std::is_same_v<E, float> && N == 4) {
    r.v = _mm_fmadd_ps(a.v, b.v, c.v);
    return r;
  } else if constexpr (N * sizeof(E) == 32) {
    if constexpr (std::is_same_v<E, float>) r.v = _mm256_fmadd_ps(a.v, b.v, c.v);
    else r.v = _mm256_fmadd_pd(a.v, b.v, c.v);
    return r;
  }
#endif
  for (int i = 0; i < N; ++i) r.v[i] = std::fma(a.v[i], b.v[i], c.v[i]);
  return r;
}

// sqrt is correctly rounded in the instruction set as in libm.
template <class E, int N>
Lanes<E, N> sqrt(const Lanes<E, N>& a) {
#if defined(__AVX__)
  if constexpr (std::is_same_v<E, float> && N == 4) {
    Lanes<E, N> r;
    r.v = _mm_sqrt_ps(a.v);
    return r;
  } else if constexpr (N * sizeof(E) == 32) {
    Lanes<E, N> r;
    if constexpr (std::is_same_v<E, float>) r.v = _mm256_sqrt_ps(a.v);
    else r.v = _mm256_sqrt_pd(a.v);
    return r;
  }
#endif
  return detail::map(a, [](E x) { return softvk::sqrt(x); });
}
template <class E, int N>
Lanes<E, N> abs(const Lanes<E, N>& a) {
  using Int = std::conditional_t<sizeof(E) == 8, int64_t, int32_t>;
  using Bits = typename detail::VectorOf<Int, N>::type;
  const Int magnitude = std::numeric_limits<Int>::max();
  Lanes<E, N> r;
  r.v = reinterpret_cast<typename Lanes<E, N>::Vector>(reinterpret_cast<Bits>(a.v) & magnitude);
  return r;
}

template <class T> T clamp(T x, T lo, T hi) { return min(max(x, lo), hi); }
template <class T> T saturate(T x) { return clamp(x, T(0), T(1)); }
template <class T> T mix(T a, T b, T t) { return a + (b - a) * t; }

// True when x is finite in every lane.
inline bool all_finite(float x) { return std::isfinite(x); }
inline bool all_finite(double x) { return std::isfinite(x); }
template <class E, int N> bool all_finite(const Lanes<E, N>& a) {
  for (int i = 0; i < N; ++i) if (!std::isfinite(a.v[i])) return false;
  return true;
}

// Quad derivatives (lane order TL, TR, BL, BR), as GLSL dFdx/dFdy with coarse
// derivatives: right minus left on the top row, bottom minus top on the left column.
// On a scalar there is no neighbour, so the derivative is 0.
template <class T> T dFdx(const T&) requires std::is_floating_point_v<T> { return T(0); }
template <class T> T dFdy(const T&) requires std::is_floating_point_v<T> { return T(0); }
template <class E> Lanes<E, 4> dFdx(const Lanes<E, 4>& a) { return Lanes<E, 4>(a.v[1] - a.v[0]); }
template <class E> Lanes<E, 4> dFdy(const Lanes<E, 4>& a) { return Lanes<E, 4>(a.v[2] - a.v[0]); }

// Quad h (0 or 1) of a pair, and a pair from two quads.
// (Shuffles: lane loops became chains of lane inserts.)
template <class E> Lanes<E, 4> quadOf(const Lanes<E, 8>& a, int h) {
  Lanes<E, 4> r;
  r.v = h == 0 ? __builtin_shufflevector(a.v, a.v, 0, 1, 2, 3) : __builtin_shufflevector(a.v, a.v, 4, 5, 6, 7);
  return r;
}
template <class E> Lanes<E, 8> pairOf(const Lanes<E, 4>& a, const Lanes<E, 4>& b) {
  Lanes<E, 8> r;
  r.v = __builtin_shufflevector(a.v, b.v, 0, 1, 2, 3, 4, 5, 6, 7);
  return r;
}
// The derivatives of each quad of a pair, as for one quad.
template <class E> Lanes<E, 8> dFdx(const Lanes<E, 8>& a) {
  return pairOf(Lanes<E, 4>(a.v[1] - a.v[0]), Lanes<E, 4>(a.v[5] - a.v[4]));
}
template <class E> Lanes<E, 8> dFdy(const Lanes<E, 8>& a) {
  return pairOf(Lanes<E, 4>(a.v[2] - a.v[0]), Lanes<E, 4>(a.v[6] - a.v[4]));
}

// -------------------------------------------------------------- vectors ---

template <class T>
struct Vec2 {
  T x{}, y{};
  constexpr Vec2() = default;
  constexpr Vec2(T x_, T y_) : x(x_), y(y_) {}
  template <class U> constexpr explicit Vec2(const Vec2<U>& o) : x(T(o.x)), y(T(o.y)) {}
  friend constexpr Vec2 operator+(const Vec2& a, const Vec2& b) { return {a.x + b.x, a.y + b.y}; }
  friend constexpr Vec2 operator-(const Vec2& a, const Vec2& b) { return {a.x - b.x, a.y - b.y}; }
  friend constexpr Vec2 operator*(const Vec2& a, const Vec2& b) { return {a.x * b.x, a.y * b.y}; }
  friend constexpr Vec2 operator*(const Vec2& a, const T& s) { return {a.x * s, a.y * s}; }
  friend constexpr Vec2 operator*(const T& s, const Vec2& a) { return {s * a.x, s * a.y}; }
};

template <class T>
struct Vec3 {
  T x{}, y{}, z{};
  constexpr Vec3() = default;
  constexpr Vec3(T x_, T y_, T z_) : x(x_), y(y_), z(z_) {}
  constexpr explicit Vec3(T s) : x(s), y(s), z(s) {}
  template <class U> constexpr explicit Vec3(const Vec3<U>& o) : x(T(o.x)), y(T(o.y)), z(T(o.z)) {}
  friend constexpr Vec3 operator+(const Vec3& a, const Vec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
  friend constexpr Vec3 operator-(const Vec3& a, const Vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
  friend constexpr Vec3 operator-(const Vec3& a) { return {-a.x, -a.y, -a.z}; }
  friend constexpr Vec3 operator*(const Vec3& a, const Vec3& b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
  friend constexpr Vec3 operator*(const Vec3& a, const T& s) { return {a.x * s, a.y * s, a.z * s}; }
  friend constexpr Vec3 operator*(const T& s, const Vec3& a) { return {s * a.x, s * a.y, s * a.z}; }
  friend constexpr Vec3 operator/(const Vec3& a, const T& s) { return {a.x / s, a.y / s, a.z / s}; }
  constexpr Vec3& operator+=(const Vec3& b) { return *this = *this + b; }
};

template <class T>
struct Vec4 {
  T x{}, y{}, z{}, w{};
  constexpr Vec4() = default;
  constexpr Vec4(T x_, T y_, T z_, T w_) : x(x_), y(y_), z(z_), w(w_) {}
  constexpr Vec4(const Vec3<T>& v, T w_) : x(v.x), y(v.y), z(v.z), w(w_) {}
  template <class U> constexpr explicit Vec4(const Vec4<U>& o) : x(T(o.x)), y(T(o.y)), z(T(o.z)), w(T(o.w)) {}
  constexpr Vec3<T> xyz() const { return {x, y, z}; }
  constexpr T& operator[](int i) { return i == 0 ? x : i == 1 ? y : i == 2 ? z : w; }
  constexpr const T& operator[](int i) const { return i == 0 ? x : i == 1 ? y : i == 2 ? z : w; }
  friend constexpr Vec4 operator+(const Vec4& a, const Vec4& b) { return {a.x + b.x, a.y + b.y, a.z + b.z, a.w + b.w}; }
  friend constexpr Vec4 operator-(const Vec4& a, const Vec4& b) { return {a.x - b.x, a.y - b.y, a.z - b.z, a.w - b.w}; }
  friend constexpr Vec4 operator*(const Vec4& a, const Vec4& b) { return {a.x * b.x, a.y * b.y, a.z * b.z, a.w * b.w}; }
  friend constexpr Vec4 operator*(const Vec4& a, const T& s) { return {a.x * s, a.y * s, a.z * s, a.w * s}; }
  friend constexpr Vec4 operator*(const T& s, const Vec4& a) { return {s * a.x, s * a.y, s * a.z, s * a.w}; }
};

// Quad h of a pair of vectors, and a pair from two quads' vectors (the lane
// helpers above, component by component).
template <class E> Vec2<Lanes<E, 4>> quadOf(const Vec2<Lanes<E, 8>>& a, int h) { return {quadOf(a.x, h), quadOf(a.y, h)}; }
template <class E> Vec4<Lanes<E, 4>> quadOf(const Vec4<Lanes<E, 8>>& a, int h) {
  return {quadOf(a.x, h), quadOf(a.y, h), quadOf(a.z, h), quadOf(a.w, h)};
}
template <class E> Vec4<Lanes<E, 8>> pairOf(const Vec4<Lanes<E, 4>>& a, const Vec4<Lanes<E, 4>>& b) {
  return {pairOf(a.x, b.x), pairOf(a.y, b.y), pairOf(a.z, b.z), pairOf(a.w, b.w)};
}

template <class T> constexpr T dot(const Vec2<T>& a, const Vec2<T>& b) { return a.x * b.x + a.y * b.y; }
template <class T> constexpr T dot(const Vec3<T>& a, const Vec3<T>& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <class T> constexpr T dot(const Vec4<T>& a, const Vec4<T>& b) { return a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w; }
template <class T> constexpr Vec3<T> cross(const Vec3<T>& a, const Vec3<T>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class T> T length(const Vec3<T>& a) { return sqrt(dot(a, a)); }
// GLSL normalize. A zero-length input gives NaN, as in GLSL; callers that can
// meet zero vectors use normalize_or (shading.md fixes the fallbacks).
template <class T> Vec3<T> normalize(const Vec3<T>& a) { return a * (T(1) / length(a)); }
template <class T> Vec3<T> normalize_or(const Vec3<T>& a, const Vec3<T>& fallback) {
  T len2 = dot(a, a);
  auto ok = len2 > T(0);
  T inv = T(1) / sqrt(select(ok, len2, T(1)));
  return {select(ok, a.x * inv, fallback.x), select(ok, a.y * inv, fallback.y), select(ok, a.z * inv, fallback.z)};
}
template <class T> Vec3<T> reflect(const Vec3<T>& i, const Vec3<T>& n) { return i - n * (T(2) * dot(n, i)); }
template <class T> Vec3<T> select(const Mask<T>& m, const Vec3<T>& a, const Vec3<T>& b) {
  return {select(m, a.x, b.x), select(m, a.y, b.y), select(m, a.z, b.z)};
}
template <class T> Vec4<T> select(const Mask<T>& m, const Vec4<T>& a, const Vec4<T>& b) {
  return {select(m, a.x, b.x), select(m, a.y, b.y), select(m, a.z, b.z), select(m, a.w, b.w)};
}
template <class T> Vec3<T> max(const Vec3<T>& a, const Vec3<T>& b) { return {max(a.x, b.x), max(a.y, b.y), max(a.z, b.z)}; }
template <class T> Vec3<T> min(const Vec3<T>& a, const Vec3<T>& b) { return {min(a.x, b.x), min(a.y, b.y), min(a.z, b.z)}; }
template <class T> Vec3<T> saturate(const Vec3<T>& a) { return {saturate(a.x), saturate(a.y), saturate(a.z)}; }
template <class T> Vec4<T> saturate(const Vec4<T>& a) { return {saturate(a.x), saturate(a.y), saturate(a.z), saturate(a.w)}; }

// ------------------------------------------------------------- matrices ---

// Column-major 4x4 matrix: m[c][r] is column c, row r (GLSL mat4 layout).
template <class T>
struct Mat4 {
  std::array<Vec4<T>, 4> col{};
  static constexpr Mat4 identity() {
    Mat4 m;
    m.col[0] = {T(1), T(0), T(0), T(0)};
    m.col[1] = {T(0), T(1), T(0), T(0)};
    m.col[2] = {T(0), T(0), T(1), T(0)};
    m.col[3] = {T(0), T(0), T(0), T(1)};
    return m;
  }
  template <class U> constexpr explicit Mat4(const Mat4<U>& o) {
    for (int c = 0; c < 4; ++c) col[c] = Vec4<T>(o.col[c]);
  }
  constexpr Mat4() = default;
  // Row r, column c.
  constexpr T at(int r, int c) const { return col[c][r]; }
  constexpr void set(int r, int c, T v) { col[c][r] = v; }
};

// M·v summed from the last column inwards, unfused:
// c0·x + (c1·y + (c2·z + c3·w)). That is the order SPIR-V's
// OpMatrixTimesVector gets in Mesa (an ffma chain from the last column,
// which llvmpipe lowers to separate multiplies and adds), so the functor
// shaders' positions match the GLSL twins' on lavapipe bit for bit; summing
// in column order instead moves depth by up to 5 ULP on perspective
// triangles (docs/conformance.md).
template <class T, class U>
Vec4<U> operator*(const Mat4<T>& m, const Vec4<U>& v) {
  Vec4<U> r;
  for (int i = 0; i < 4; ++i) {
    r[i] = U(m.col[0][i]) * v.x + (U(m.col[1][i]) * v.y + (U(m.col[2][i]) * v.z + U(m.col[3][i]) * v.w));
  }
  return r;
}
template <class T>
Mat4<T> operator*(const Mat4<T>& a, const Mat4<T>& b) {
  Mat4<T> r;
  for (int c = 0; c < 4; ++c) r.col[c] = a * b.col[c];
  return r;
}

}  // namespace softvk
