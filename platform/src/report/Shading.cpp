#include "Shading.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace grug {

namespace {

struct Children {
    int shadows = 0, lit = 0, aoRays = 0, aoOpen = 0;
    glm::vec3 reflected{0.0f}, refracted{0.0f};
    bool hasReflection = false, hasRefraction = false;
};

// What the children of job k found: they are named (pixel, path * 16 + slot).
Children childrenOf(const RayJob& job, const std::vector<RayJob>& jobs, const std::vector<Hit>& hits,
                    const std::vector<glm::vec3>& colour, const std::unordered_map<RayName, size_t, RayNameHash>& byKey)
{
    Children c;
    for (uint64_t slot = 0; slot < 16; ++slot) {
        const auto it = byKey.find(RayName{job.pixel, job.path * 16 + slot});
        if (it == byKey.end()) continue;
        const RayJob& ch = jobs[it->second];
        const bool blocked = hits[it->second].valid();
        if (ch.type == RayType::Shadow) {
            ++c.shadows;
            c.lit += !blocked;
        } else if (ch.type == RayType::Ao) {
            ++c.aoRays;
            c.aoOpen += !blocked;
        } else if (ch.type == RayType::Reflection) {
            c.reflected = colour[it->second];
            c.hasReflection = true;
        } else if (ch.type == RayType::Refraction) {
            c.refracted = colour[it->second];
            c.hasRefraction = true;
        }
    }
    return c;
}

glm::vec3 faceNormal(const Scene& scene, int32_t prim)
{
    const auto& tri = scene.triangles[size_t(prim)];
    const glm::vec3 a = scene.positions[tri[0]], b = scene.positions[tri[1]], c = scene.positions[tri[2]];
    glm::vec3 n = glm::cross(b - a, c - a);
    const float len = glm::length(n);
    return len > 0.0f ? n / len : glm::vec3(0, 1, 0);
}

} // namespace

void shadeRays(FrameLayers& f, const Scene& scene, const std::vector<RayJob>& jobs, const std::vector<Hit>& hits,
               uint64_t firstPixel, size_t primaries)
{
    std::unordered_map<RayName, size_t, RayNameHash> byKey;
    byKey.reserve(jobs.size());
    for (size_t i = 0; i < jobs.size(); ++i) byKey[nameOf(jobs[i])] = i;
    std::vector<glm::vec3> colour(jobs.size(), glm::vec3(0.05f));
    std::vector<glm::vec3> normal(jobs.size(), glm::vec3(0.0f));
    for (size_t k = jobs.size(); k-- > 0;) { // children come after their parents
        const RayJob& job = jobs[k];
        const Hit& hit = hits[k];
        if (job.type == RayType::Shadow || job.type == RayType::Ao || !hit.valid()) continue;
        const glm::vec3 n = faceNormal(scene, hit.prim);
        normal[k] = n;
        const Material& m = scene.materials[scene.triMaterial[size_t(hit.prim)]];
        const float headlight = std::abs(glm::dot(n, glm::normalize(job.ray.d)));
        const Children c = childrenOf(job, jobs, hits, colour, byKey);
        float light = c.shadows ? 0.15f + 0.85f * float(c.lit) / float(c.shadows) * (0.3f + 0.7f * headlight)
                                : 0.15f + 0.85f * headlight;
        if (c.aoRays) light *= 0.4f + 0.6f * float(c.aoOpen) / float(c.aoRays);
        glm::vec3 col = m.baseColor * light + m.emissive * m.emissiveStrength;
        if (c.hasReflection) col = glm::mix(col, c.reflected * m.baseColor, std::min(1.0f, m.metallic));
        if (c.hasRefraction) col = glm::mix(col, c.refracted, std::min(1.0f, m.transmission));
        colour[k] = col;
    }
    const size_t pixels = f.pixelCount();
    for (size_t i = 0; i < primaries && i < jobs.size() && firstPixel + i < pixels; ++i) {
        const size_t px = size_t(firstPixel + i);
        for (int c = 0; c < 3; ++c) {
            f.color[3 * px + size_t(c)] = colour[i][c];
            f.normal[3 * px + size_t(c)] = normal[i][c];
        }
        if (hits[i].valid()) {
            f.depth[px] = hits[i].t;
            f.primId[px] = uint32_t(hits[i].prim);
        }
    }
}

} // namespace grug
