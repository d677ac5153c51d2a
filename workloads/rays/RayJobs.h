// Ray jobs: every ray a run traces, primary or secondary, with its type and its
// place in the ray tree. Secondary rays are made on the fly from a finished ray's
// hit, by SecondaryRays, only for the effects the scene calls for (EffectReport):
// a scene without lights gets no shadow rays, and so on. Children depend only on
// the parent job and its hit, so every scheme and every mode spawns the same rays.
//
// A job is named by (pixel, path) independently of completion order: a primary
// ray's path is 1; a child's path is parentPath * 16 + its slot among the parent's
// children (at most 16 children, at most 15 levels).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "effects/EffectAnalysis.h"
#include "geometry/Ray.h"
#include "geometry/Scene.h"

namespace grug {

enum class RayType : uint8_t { Primary, Shadow, Reflection, Refraction, Ao };
constexpr int kRayTypeCount = 5;
const char* rayTypeName(RayType t);

struct RayJob {
    Ray ray;
    Query query = Query::Closest;
    RayType type = RayType::Primary;
    uint8_t depth = 0; // bounces from the camera (primary and its shadow rays: 0)
    uint32_t pixel = 0;
    uint64_t path = 1;
    int32_t light = -1; // shadow rays: punctual light index, or -2 for an area-light sample
};

std::vector<RayJob> primaryJobs(const std::vector<Ray>& rays, Query q);

struct RayName {
    uint32_t pixel;
    uint64_t path;
    bool operator==(const RayName& o) const { return pixel == o.pixel && path == o.path; }
};
struct RayNameHash {
    size_t operator()(const RayName& n) const
    {
        uint64_t z = n.path * 0x9E3779B97F4A7C15ull ^ (uint64_t(n.pixel) << 1);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        return size_t(z ^ (z >> 27));
    }
};
inline RayName nameOf(const RayJob& j)
{
    return {j.pixel, j.path};
}

class SecondaryRays {
public:
    SecondaryRays(const Scene& scene, const EffectReport& fx, const EffectPolicy& policy, uint64_t seed);
    // Whether any effect runs: when none does, a run needs no secondary machinery at all.
    bool any() const { return m_shadows || m_reflections || m_refractions || m_ao; }
    // Appends the children of a finished job (none for shadow and AO rays, or misses).
    void spawn(const RayJob& job, const Hit& hit, std::vector<RayJob>& out) const;

private:
    const Scene& m_scene;
    const EffectReport& m_fx;
    EffectPolicy m_policy;
    uint64_t m_seed;
    bool m_shadows, m_reflections, m_refractions, m_ao;
    std::vector<uint32_t> m_emissiveTris;
    float m_aoRadius = 1.0f;
};

} // namespace grug
