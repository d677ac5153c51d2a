#include "RayGenerators.h"

#include <cmath>

namespace grug::test {

namespace {
glm::vec3 randomDir(Rng& r)
{
    for (;;) {
        glm::vec3 d(r.range(-1, 1), r.range(-1, 1), r.range(-1, 1));
        const float l = glm::length(d);
        if (l > 0.05f && l <= 1.0f) return d / l;
    }
}
glm::vec3 randomOrigin(Rng& r, const Aabb& b)
{
    const glm::vec3 e = b.extent();
    const glm::vec3 lo = b.lo - 0.2f * e, hi = b.hi + 0.2f * e;
    return {r.range(lo.x, hi.x), r.range(lo.y, hi.y), r.range(lo.z, hi.z)};
}
} // namespace

std::vector<Ray> randomRays(const Scene& s, size_t n, uint64_t seed)
{
    Rng r(seed);
    const Aabb b = s.bounds();
    std::vector<Ray> rays(n);
    for (auto& ray : rays) {
        ray.o = randomOrigin(r, b);
        ray.d = randomDir(r);
    }
    return rays;
}

std::vector<Ray> adversarialRays(const Scene& s, size_t n, uint64_t seed)
{
    Rng r(seed);
    const Aabb b = s.bounds();
    std::vector<Ray> rays;
    rays.reserve(n);
    while (rays.size() < n && !s.triangles.empty()) {
        const auto& tri = s.triangles[r.below(uint32_t(s.triangles.size()))];
        const glm::vec3 v0 = s.positions[tri[0]], v1 = s.positions[tri[1]], v2 = s.positions[tri[2]];
        glm::vec3 target;
        switch (r.below(4)) {
        case 0:
            target = (r.below(3) == 0 ? v0 : (r.below(2) ? v1 : v2));
            break; // a vertex
        case 1:
            target = 0.5f * (v0 + v1);
            break; // an edge midpoint
        case 2: {
            const float f = r.uniform();
            target = v1 + f * (v2 - v1); // a point on an edge
            break;
        }
        default:
            target = (v0 + v1 + v2) / 3.0f;
            break;
        }
        Ray ray;
        switch (r.below(3)) {
        case 0: { // axis-aligned towards the target
            const int a = int(r.below(3));
            ray.d = glm::vec3(0);
            ray.d[a] = r.below(2) ? 1.0f : -1.0f;
            ray.o = target - ray.d * (b.extent()[a] + 1.0f);
            break;
        }
        default:
            ray.o = randomOrigin(r, b);
            ray.d = target - ray.o;
            if (glm::length(ray.d) == 0.0f) ray.d = glm::vec3(0, 0, 1);
            break;
        }
        rays.push_back(ray);
    }
    return rays;
}

std::vector<Ray> inPlaneRays(const Scene& s, const std::vector<std::pair<int, float>>& planes, size_t n, uint64_t seed)
{
    Rng r(seed);
    const Aabb b = s.bounds();
    std::vector<Ray> rays;
    if (planes.empty()) return rays;
    for (size_t i = 0; i < n; ++i) {
        const auto& [axis, pos] = planes[r.below(uint32_t(planes.size()))];
        Ray ray;
        ray.o = randomOrigin(r, b);
        ray.o[axis] = pos;
        ray.d = randomDir(r);
        ray.d[axis] = r.below(2) ? 0.0f : -0.0f;
        if (glm::length(ray.d) == 0.0f) ray.d[(axis + 1) % 3] = 1.0f;
        rays.push_back(ray);
    }
    return rays;
}

} // namespace grug::test
