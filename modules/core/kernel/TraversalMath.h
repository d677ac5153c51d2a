// Conservative float arithmetic shared by the traversals.
//
// Traversal decisions (which child to visit, when to stop) are made in float, as
// hardware would, but always conservatively: an interval is widened by a relative
// margin so that rounding can only cause an extra visit, never a missed triangle.
// The triangle test itself is the single, exact arbiter of hits, and it is the
// same function the brute-force oracle uses; so the traversals return the same
// hit as brute force, bit for bit.
#pragma once

#include <cmath>
#include <limits>

#include <glm/glm.hpp>

#include "geometry/Aabb.h"

namespace grug {

// Relative slack for plane and box distances: about 8 float ulps (2^-20).
constexpr float kPlaneEps = 1.0f / 1048576.0f;
// Relative slack for stopping: 2^-18, above the triangle test's t error bound.
constexpr float kStopEps = 1.0f / 262144.0f;

// (p - o) / d along one axis, with 0 when p == o (so that an infinite 1/d never gives
// NaN). When 1/d overflowed (|d| below about 3e-39, a denormal) the division is done
// directly: delta * inf would put a plane at a finite distance at infinity.
inline float planeT(float p, float o, float d, float invD)
{
    const float delta = p - o;
    if (delta == 0.0f) return 0.0f;
    return std::isinf(invD) ? delta / d : delta * invD;
}

inline float widenDown(float t)
{
    return t >= 0.0f ? t * (1.0f - kPlaneEps) : t * (1.0f + kPlaneEps);
}
inline float widenUp(float t)
{
    return t >= 0.0f ? t * (1.0f + kPlaneEps) : t * (1.0f - kPlaneEps);
}

// Clips the ray to a closed box, widened by kPlaneEps relative and by `slack`
// absolute (kPlaneEps * the ray's tScale, see rayTScale). The absolute part matters
// for a distance near 0: the triangle test's t error is relative to the coordinates'
// magnitude, not to t, so a ray starting a sub-ulp distance outside a flat box and
// moving away can still hit a triangle in it at t ~ 1e-42 (fuzzer finding F7).
// Returns false on a miss. Axes with a zero direction component constrain only by the
// origin's position.
inline bool clipToBox(const glm::vec3& o, const glm::vec3& d, const glm::vec3& invD, const Aabb& b, float slack,
                      float& t0, float& t1)
{
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0.0f) {
            if (o[a] < b.lo[a] || o[a] > b.hi[a]) return false;
            continue;
        }
        float tn = planeT(b.lo[a], o[a], d[a], invD[a]);
        float tf = planeT(b.hi[a], o[a], d[a], invD[a]);
        if (tn > tf) std::swap(tn, tf);
        t0 = std::max(t0, widenDown(tn) - slack);
        t1 = std::min(t1, widenUp(tf) + slack);
    }
    return t0 <= t1;
}

// Distance scale of a ray for stopping margins: the t it takes to cross the
// largest coordinate magnitude involved.
inline float rayTScale(const glm::vec3& o, const glm::vec3& d, const Aabb& sceneBox)
{
    const glm::vec3 m = glm::max(glm::abs(sceneBox.lo), glm::abs(sceneBox.hi));
    const float coord =
        std::max(std::max(m.x, m.y), m.z) + std::max(std::max(std::abs(o.x), std::abs(o.y)), std::abs(o.z));
    const glm::vec3 ad = glm::abs(d);
    const float dmax = std::max(std::max(ad.x, ad.y), ad.z);
    return coord / dmax;
}

// True when a hit at t is certainly closer than anything at or beyond tNext.
inline bool certainlyBefore(float t, float tNext, float tScale)
{
    return t + kStopEps * (std::abs(t) + tScale) < tNext;
}

} // namespace grug
