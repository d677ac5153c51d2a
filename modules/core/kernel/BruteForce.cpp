#include "BruteForce.h"

#include "Intersect.h"

namespace grug {

Hit bruteForce(const Scene& scene, const Ray& ray, Query q)
{
    Hit best;
    if (!rayIsValid(ray)) return best;
    const RayPre pre = precompute(ray);
    for (size_t i = 0; i < scene.triangles.size(); ++i) {
        const auto& tri = scene.triangles[i];
        float t, u, v;
        if (intersectTriangle(pre, scene.positions[tri[0]], scene.positions[tri[1]], scene.positions[tri[2]], ray.tmin,
                              ray.tmax, t, u, v) &&
            closer(t, int32_t(i), best)) {
            best = {int32_t(i), t, u, v};
            if (q == Query::Any) break;
        }
    }
    return best;
}

} // namespace grug
