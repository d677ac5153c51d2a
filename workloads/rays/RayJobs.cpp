#include "rays/RayJobs.h"

#include <cmath>
#include <limits>

namespace grug {

const char* rayTypeName(RayType t)
{
    switch (t) {
    case RayType::Primary:
        return "primary";
    case RayType::Shadow:
        return "shadow";
    case RayType::Reflection:
        return "reflection";
    case RayType::Refraction:
        return "refraction";
    case RayType::Ao:
        return "ao";
    }
    return "?";
}

std::vector<RayJob> primaryJobs(const std::vector<Ray>& rays, Query q)
{
    std::vector<RayJob> jobs(rays.size());
    for (size_t i = 0; i < rays.size(); ++i) {
        jobs[i].ray = rays[i];
        jobs[i].query = q;
        jobs[i].pixel = uint32_t(i);
        jobs[i].path = 1;
    }
    return jobs;
}

namespace {

// Order-independent randomness: a hash of the job's key and a sample index.
double hashUniform(uint64_t seed, const RayJob& job, uint64_t sample)
{
    uint64_t z = seed * 0x9E3779B97F4A7C15ull ^ job.path * 0xBF58476D1CE4E5B9ull ^
                 (sample + 1) * 0x94D049BB133111EBull ^ (uint64_t(job.pixel) << 20);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return double(z >> 11) * (1.0 / 9007199254740992.0);
}

// The hit point, and an origin pushed off the surface on the chosen side by a
// margin that grows with the coordinates' magnitude (a few thousand float ulps),
// well above the watertight test's error, so a spawned ray cannot hit its own
// surface again.
glm::dvec3 offsetPoint(const glm::dvec3& p, const glm::dvec3& n, double side)
{
    const double mag = std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z), 1e-3});
    const double eps = mag * 2e-5;
    return p + n * (eps * side);
}

} // namespace

SecondaryRays::SecondaryRays(const Scene& scene, const EffectReport& fx, const EffectPolicy& policy, uint64_t seed)
    : m_scene(scene), m_fx(fx), m_policy(policy), m_seed(seed), m_shadows(fx.shadows.enabled),
      m_reflections(fx.reflections.enabled), m_refractions(fx.refractions.enabled), m_ao(fx.ao.enabled)
{
    for (uint32_t t = 0; t < scene.triangles.size(); ++t) {
        const Material& m = scene.materials[scene.triMaterial[t]];
        const glm::vec3 e = m.emissive * m.emissiveStrength;
        if (e.x > 0 || e.y > 0 || e.z > 0) m_emissiveTris.push_back(t);
    }
    const Aabb b = scene.bounds();
    m_aoRadius = std::max(1e-6f, 0.05f * glm::length(b.extent()));
}

void SecondaryRays::spawn(const RayJob& job, const Hit& hit, std::vector<RayJob>& out) const
{
    if (!hit.valid() || job.type == RayType::Shadow || job.type == RayType::Ao) return;
    const auto& tri = m_scene.triangles[size_t(hit.prim)];
    const glm::dvec3 a(m_scene.positions[tri[0]]), b(m_scene.positions[tri[1]]), c(m_scene.positions[tri[2]]);
    glm::dvec3 n = glm::cross(b - a, c - a);
    const double nl = glm::length(n);
    if (!(nl > 0)) return;
    n /= nl;
    const glm::dvec3 d(job.ray.d);
    const glm::dvec3 p = glm::dvec3(job.ray.o) + double(hit.t) * d;
    if (glm::dot(n, d) > 0) n = -n; // face the incoming ray
    const uint32_t matIndex = m_scene.triMaterial[size_t(hit.prim)];
    const Material& mat = m_scene.materials[matIndex];
    const glm::dvec3 front = offsetPoint(p, n, 1.0);
    uint64_t slot = 0;
    auto child = [&](RayType type, const glm::dvec3& o, const glm::dvec3& dir, float tmax, Query q, int32_t light) {
        RayJob j;
        j.ray.o = glm::vec3(o);
        j.ray.d = glm::vec3(dir);
        j.ray.tmin = 0.0f;
        j.ray.tmax = tmax;
        j.query = q;
        j.type = type;
        j.depth = uint8_t(job.depth + (type == RayType::Reflection || type == RayType::Refraction ? 1 : 0));
        j.pixel = job.pixel;
        j.path = job.path * 16 + slot++;
        j.light = light;
        if (glm::length(j.ray.d) > 0.0f && slot <= 16) out.push_back(j);
    };
    if (m_shadows) {
        for (size_t li = 0; li < m_scene.lights.size(); ++li) {
            const Light& L = m_scene.lights[li];
            if (L.type == LightType::Directional) {
                child(RayType::Shadow, front, -glm::dvec3(L.direction), std::numeric_limits<float>::infinity(),
                      Query::Any, int32_t(li));
                continue;
            }
            const glm::dvec3 to = glm::dvec3(L.position) - front;
            if (L.type == LightType::Spot) {
                const double cosAng = glm::dot(glm::normalize(-to), glm::dvec3(L.direction));
                if (cosAng < std::cos(double(L.outerCone))) continue; // outside the cone: no light, no ray
            }
            child(RayType::Shadow, front, to, 1.0f - 1e-4f, Query::Any, int32_t(li));
        }
        for (int s = 0; s < m_policy.areaLightSamples && !m_emissiveTris.empty(); ++s) {
            const double u1 = hashUniform(m_seed, job, uint64_t(3 * s)),
                         u2 = hashUniform(m_seed, job, uint64_t(3 * s + 1)),
                         u3 = hashUniform(m_seed, job, uint64_t(3 * s + 2));
            const uint32_t lt =
                m_emissiveTris[std::min(m_emissiveTris.size() - 1, size_t(u1 * double(m_emissiveTris.size())))];
            if (int32_t(lt) == hit.prim) continue;
            const auto& t2 = m_scene.triangles[lt];
            const double su = std::sqrt(u2);
            const glm::dvec3 q = (1 - su) * glm::dvec3(m_scene.positions[t2[0]]) +
                                 su * (1 - u3) * glm::dvec3(m_scene.positions[t2[1]]) +
                                 su * u3 * glm::dvec3(m_scene.positions[t2[2]]);
            child(RayType::Shadow, front, q - front, 1.0f - 1e-4f, Query::Any, -2);
        }
    }
    if (m_reflections && m_fx.materialReflects[matIndex] && job.depth < m_policy.maxDepth) {
        const glm::dvec3 r = d - 2.0 * glm::dot(d, n) * n;
        child(RayType::Reflection, front, r, std::numeric_limits<float>::infinity(), Query::Closest, -1);
    }
    if (m_refractions && m_fx.materialRefracts[matIndex] && job.depth < m_policy.maxDepth) {
        // Entering when the ray came from the side the geometric normal points to.
        const glm::dvec3 ng = glm::normalize(glm::cross(b - a, c - a));
        const bool entering = glm::dot(ng, d) < 0;
        const double eta = entering ? 1.0 / double(mat.ior) : double(mat.ior);
        const glm::dvec3 dn = glm::normalize(d);
        const double cosi = -glm::dot(n, dn);
        const double k = 1 - eta * eta * (1 - cosi * cosi);
        if (k >= 0) { // otherwise total internal reflection: no refracted ray
            const glm::dvec3 t = eta * dn + (eta * cosi - std::sqrt(k)) * n;
            child(RayType::Refraction, offsetPoint(p, n, -1.0), t, std::numeric_limits<float>::infinity(),
                  Query::Closest, -1);
        }
    }
    if (m_ao && job.type == RayType::Primary) {
        // Cosine-weighted directions around the facing normal.
        const glm::dvec3 tx = glm::normalize(std::abs(n.x) > 0.5 ? glm::cross(n, glm::dvec3(0, 1, 0))
                                                                 : glm::cross(n, glm::dvec3(1, 0, 0)));
        const glm::dvec3 ty = glm::cross(n, tx);
        for (int s = 0; s < m_policy.aoRays; ++s) {
            const double u1 = hashUniform(m_seed ^ 0xA0, job, uint64_t(2 * s));
            const double u2 = hashUniform(m_seed ^ 0xA0, job, uint64_t(2 * s + 1));
            const double r = std::sqrt(u1), phi = 6.283185307179586 * u2;
            const glm::dvec3 dir = r * std::cos(phi) * tx + r * std::sin(phi) * ty + std::sqrt(1 - u1) * n;
            child(RayType::Ao, front, dir, m_aoRadius, Query::Any, -1);
        }
    }
}

} // namespace grug
