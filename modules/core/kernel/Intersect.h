// Watertight ray/triangle intersection (Woop, Benthin & Wald, JCGT 2013).
//
// Why this test: edges are evaluated with the same operands, in the same order, by
// the two triangles that share them, so a ray through a shared edge or vertex can
// never slip between them (no "cracks"). The 2-D edge functions U, V, W are
// recomputed in double when one comes out exactly zero, as the paper recommends.
//
// Error bounds: U, V, W and T are each a few float operations on the ray-relative
// vertices; the reported t has a relative error of a few ulps with respect to the
// magnitude of the vertex coordinates relative to the origin (pbrt-v4 §6.8.4 derives
// deltaT = 3 (gamma3 maxE + deltaE) for the same construction). The traversals keep a
// conservative margin of 2^-18 (relative) well above that, see TraversalMath.h.
//
// Interval convention: a hit is reported when tmin <= t <= tmax (closed at both ends),
// t is finite, and the determinant is non-zero. Back faces are hit too (no culling).
// Zero-area triangles never hit (checked exactly when an edge function is zero).
#pragma once

#include <glm/glm.hpp>

#include "geometry/Ray.h"

namespace grug {

// Per-ray constants of the test (the shear and axis permutation).
struct RayPre {
    glm::vec3 o;
    int kx = 0, ky = 1, kz = 2;
    float sx = 0, sy = 0, sz = 1;
};

// A ray is valid when origin and direction are finite, the direction is not zero,
// and 0 <= tmin <= tmax with neither NaN. Invalid rays miss everything, in every scheme,
// without touching memory.
bool rayIsValid(const Ray& r);

// Why a ray is not valid: the first of these it has, in this order (None: valid).
//   Nan            a NaN in the origin, direction, tmin or tmax
//   Infinite       an infinite origin or direction component
//   ZeroDirection  direction (0, 0, 0)
//   NegativeTmin   tmin < 0 (the traversals walk forwards from the origin)
//   TminAboveTmax  tmin > tmax (an empty interval)
enum class RayFault : uint8_t { None, Nan, Infinite, ZeroDirection, NegativeTmin, TminAboveTmax };
constexpr int kRayFaultCount = 6;
RayFault rayFault(const Ray& r);
const char* rayFaultName(RayFault f); // "nan", "infinite", "zero_direction", "negative_tmin", "tmin_above_tmax"

// The scene coordinate range the test is exact enough in (docs/ARCHITECTURE.md, "Scene
// limits"). T = U*az + V*bz + W*cz is a cubic in the ray-relative coordinates: with every
// coordinate and ray origin within +-M, |a - o| <= L = 2M per axis, |U| <= 8 L^2 and, for a
// unit direction, |az| <= sqrt(3) L, so |T| <= 24 sqrt(3) L^3, which stays below FLT_MAX
// (2^128) for M <= 2^39 (worst case; typical scenes break at 2^41-2^42: every hit is lost).
// At the small end T must stay a normal float (above 2^-126) for triangles much smaller
// than their distance from the ray origin: a scene spanning 2^-30 keeps T above 2^-100
// for triangles down to 2^-10 of the scene; below 2^-35 t errors of 1e-4 appear, below
// 2^-45 wrong hits. (GridSpace itself is exact at any scale: it works in double.)
constexpr float kMaxSceneCoordinate = 0x1p39f; // 5.5e11: largest |coordinate| supported
constexpr float kMinSceneExtent = 0x1p-30f;    // 9.3e-10: smallest bounding-box side supported

// The ray every scheme traces: a direction component whose ratio to the major one
// underflows to zero in float (|d_minor / d_major| below the smallest subnormal) is set
// to a zero of the same sign. The triangle test's shear already sees that component as
// zero (sx or sy is 0), so box clips, split planes and the DDA must see the same ray,
// or a scheme can reject by an exact box test what the triangle test hits (fuzzer
// finding F5). Hits are unchanged: the test only uses the ratios and d_major.
Ray canonicalRay(const Ray& r);

RayPre precompute(const Ray& r);

// Returns true and sets t, u, v (barycentrics of v1, v2) on a hit inside [tmin, tmax].
bool intersectTriangle(const RayPre& pre, const glm::vec3& v0, const glm::vec3& v1, const glm::vec3& v2, float tmin,
                       float tmax, float& t, float& u, float& v);

} // namespace grug
