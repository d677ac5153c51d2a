// Rays and hits in world space. A ray covers the parameter interval [tmin, tmax]
// (both ends closed). A hit names the triangle by its index in the global triangle order.
#pragma once

#include <cstdint>
#include <limits>

#include <glm/glm.hpp>

namespace grug {

struct Ray {
    glm::vec3 o{0.0f};
    glm::vec3 d{0.0f, 0.0f, 1.0f};
    float tmin = 0.0f;
    float tmax = std::numeric_limits<float>::infinity();
};

struct Hit {
    int32_t prim = -1; // -1: miss
    float t = std::numeric_limits<float>::infinity();
    float u = 0.0f, v = 0.0f; // barycentrics of vertices 1 and 2

    bool valid() const { return prim >= 0; }
};

// Closest-hit order: smaller t wins; an exact tie goes to the smaller triangle index.
// Every traversal and the brute-force oracle use this one rule, so that hits are
// bit-identical whatever order triangles are visited in.
inline bool closer(float t, int32_t prim, const Hit& best)
{
    return t < best.t || (t == best.t && (best.prim < 0 || prim < best.prim));
}

inline bool sameHit(const Hit& a, const Hit& b)
{
    return a.prim == b.prim && (a.prim < 0 || a.t == b.t);
}

enum class Query : uint8_t { Closest, Any };

} // namespace grug
