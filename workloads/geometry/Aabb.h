// Axis-aligned boxes in float (what hardware sees) and double (what the builders clip with).
#pragma once

#include <algorithm>
#include <limits>

#include <glm/glm.hpp>

namespace grug {

template <typename V> struct AabbT {
    using S = typename V::value_type;
    V lo{std::numeric_limits<S>::infinity()};
    V hi{-std::numeric_limits<S>::infinity()};

    bool empty() const { return lo.x > hi.x || lo.y > hi.y || lo.z > hi.z; }
    void extend(const V& p)
    {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    void extend(const AabbT& b)
    {
        lo = glm::min(lo, b.lo);
        hi = glm::max(hi, b.hi);
    }
    V extent() const { return empty() ? V(0) : hi - lo; }
    S surfaceArea() const
    {
        if (empty()) return S(0);
        V e = hi - lo;
        return S(2) * (e.x * e.y + e.y * e.z + e.z * e.x);
    }
    int longestAxis() const
    {
        V e = extent();
        return (e.x >= e.y && e.x >= e.z) ? 0 : (e.y >= e.z ? 1 : 2);
    }
    // Closed-box overlap: touching boxes overlap.
    bool overlaps(const AabbT& b) const
    {
        return lo.x <= b.hi.x && b.lo.x <= hi.x && lo.y <= b.hi.y && b.lo.y <= hi.y && lo.z <= b.hi.z && b.lo.z <= hi.z;
    }
    AabbT intersect(const AabbT& b) const { return {glm::max(lo, b.lo), glm::min(hi, b.hi)}; }
};

using Aabb = AabbT<glm::vec3>;
using AabbD = AabbT<glm::dvec3>;

inline AabbD toDouble(const Aabb& b)
{
    return {glm::dvec3(b.lo), glm::dvec3(b.hi)};
}

} // namespace grug
