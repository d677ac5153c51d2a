// Internal to workloads/procedural: the PRNG, value noise and mesh builder the
// generators share. Everything here is integer arithmetic or plain IEEE float ops
// (no libm beyond floor/sqrt, which are exact), so results match across platforms.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "geometry/Error.h"
#include "geometry/Scene.h"

namespace grug::proc {

constexpr float kPi = 3.14159265358979f;

// splitmix64 finaliser: a strong 64-bit mix defined by integer ops only.
inline uint64_t mix64(uint64_t z)
{
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

// splitmix64 stream. 24-bit floats are exact in float, so uniform() never rounds to 1.
class Rng {
public:
    explicit Rng(uint64_t seed) : m_state(mix64(seed ^ 0x5851f42d4c957f2dull)) {}
    uint64_t next()
    {
        m_state += 0x9e3779b97f4a7c15ull;
        return mix64(m_state);
    }
    float uniform() { return float(next() >> 40) * (1.0f / 16777216.0f); } // [0, 1)
    float uniform(float lo, float hi) { return lo + (hi - lo) * uniform(); }

private:
    uint64_t m_state;
};

// Value at an integer lattice point, in [-1, 1).
inline float latticeValue(uint64_t seed, int64_t x, int64_t y, int64_t z)
{
    uint64_t h = seed * 0x9e3779b97f4a7c15ull + uint64_t(x) * 0xd6e8feb86659fd93ull +
                 uint64_t(y) * 0xa0761d6478bd642full + uint64_t(z) * 0xe7037ed1a0b428dbull;
    return float(mix64(h) >> 40) * (2.0f / 16777216.0f) - 1.0f;
}

inline float fade(float t)
{
    return t * t * (3.0f - 2.0f * t);
}

inline float valueNoise2(uint64_t seed, float x, float y)
{
    float fx = std::floor(x), fy = std::floor(y);
    auto ix = int64_t(fx), iy = int64_t(fy);
    float tx = fade(x - fx), ty = fade(y - fy);
    float v00 = latticeValue(seed, ix, iy, 0), v10 = latticeValue(seed, ix + 1, iy, 0);
    float v01 = latticeValue(seed, ix, iy + 1, 0), v11 = latticeValue(seed, ix + 1, iy + 1, 0);
    float a = v00 + (v10 - v00) * tx, b = v01 + (v11 - v01) * tx;
    return a + (b - a) * ty;
}

inline float valueNoise3(uint64_t seed, const glm::vec3& p)
{
    glm::vec3 f = glm::floor(p);
    auto ix = int64_t(f.x), iy = int64_t(f.y), iz = int64_t(f.z);
    glm::vec3 t = p - f;
    t = {fade(t.x), fade(t.y), fade(t.z)};
    float c[2][2];
    for (int dz = 0; dz < 2; ++dz)
        for (int dy = 0; dy < 2; ++dy) {
            float v0 = latticeValue(seed, ix, iy + dy, iz + dz);
            float v1 = latticeValue(seed, ix + 1, iy + dy, iz + dz);
            c[dz][dy] = v0 + (v1 - v0) * t.x;
        }
    float a = c[0][0] + (c[0][1] - c[0][0]) * t.y;
    float b = c[1][0] + (c[1][1] - c[1][0]) * t.y;
    return a + (b - a) * t.z;
}

// Fractal sums normalised to about [-1, 1]. The 2.03 lacunarity keeps octave lattices
// from lining up, which would show as grid artefacts.
inline float fbm2(uint64_t seed, float x, float y, int octaves)
{
    float sum = 0.0f, amp = 1.0f, norm = 0.0f;
    for (int o = 0; o < octaves; ++o) {
        sum += amp * valueNoise2(seed + uint64_t(o) * 0x632be59bd9b4e019ull, x, y);
        norm += amp;
        amp *= 0.5f;
        x *= 2.03f;
        y *= 2.03f;
    }
    return sum / norm;
}

inline float fbm3(uint64_t seed, glm::vec3 p, int octaves)
{
    float sum = 0.0f, amp = 1.0f, norm = 0.0f;
    for (int o = 0; o < octaves; ++o) {
        sum += amp * valueNoise3(seed + uint64_t(o) * 0x632be59bd9b4e019ull, p);
        norm += amp;
        amp *= 0.5f;
        p *= 2.03f;
    }
    return sum / norm;
}

// A camera at `eye` looking at `target`, with up orthogonalised against the view direction.
inline Camera lookAt(const std::string& name, glm::vec3 eye, glm::vec3 target, float yfov)
{
    Camera c;
    c.name = name;
    c.eye = eye;
    c.forward = glm::normalize(target - eye);
    glm::vec3 right = glm::normalize(glm::cross(c.forward, glm::vec3(0.0f, 1.0f, 0.0f)));
    c.up = glm::normalize(glm::cross(right, c.forward));
    c.yfov = yfov;
    return c;
}

inline Material diffuse(const std::string& name, glm::vec3 color)
{
    Material m;
    m.name = name;
    m.baseColor = color;
    m.doubleSided = true; // procedural meshes only promise outward-ish winding
    return m;
}

// Appends to a Scene, always filling one normal per position. triangle() winds each
// triangle so its geometric normal agrees with its vertex normals: generators then only
// need correct normals, not hand-checked vertex order.
class MeshBuilder {
public:
    explicit MeshBuilder(Scene& scene) : m_scene(scene) {}

    void reserve(uint64_t vertices, uint64_t triangles)
    {
        m_scene.positions.reserve(m_scene.positions.size() + vertices);
        m_scene.normals.reserve(m_scene.normals.size() + vertices);
        m_scene.triangles.reserve(m_scene.triangles.size() + triangles);
        m_scene.triMaterial.reserve(m_scene.triMaterial.size() + triangles);
    }
    uint32_t material(const Material& m)
    {
        m_scene.materials.push_back(m);
        return uint32_t(m_scene.materials.size() - 1);
    }
    uint32_t vertexCount() const { return uint32_t(m_scene.positions.size()); }
    size_t triangleCount() const { return m_scene.triangles.size(); }
    uint32_t vertex(const glm::vec3& p, const glm::vec3& n)
    {
        GRUG_CHECK(m_scene.positions.size() < std::numeric_limits<uint32_t>::max(),
                   "procedural scene exceeds 32-bit vertex indices");
        m_scene.positions.push_back(p);
        m_scene.normals.push_back(n);
        return uint32_t(m_scene.positions.size() - 1);
    }
    void triangle(uint32_t a, uint32_t b, uint32_t c, uint32_t mat)
    {
        const auto& P = m_scene.positions;
        const auto& N = m_scene.normals;
        glm::vec3 g = glm::cross(P[b] - P[a], P[c] - P[a]);
        if (glm::dot(g, N[a] + N[b] + N[c]) < 0.0f) std::swap(b, c);
        rawTriangle(a, b, c, mat);
    }
    // Two triangles over the quad a-b-c-d (in order around its edge).
    void quad(uint32_t a, uint32_t b, uint32_t c, uint32_t d, uint32_t mat)
    {
        triangle(a, b, c, mat);
        triangle(a, c, d, mat);
    }
    // For copies of an already-wound mesh: no orientation test.
    void rawTriangle(uint32_t a, uint32_t b, uint32_t c, uint32_t mat)
    {
        m_scene.triangles.emplace_back(a, b, c);
        m_scene.triMaterial.push_back(mat);
    }
    // Replaces the normals of vertices from `firstVertex` on with area-weighted averages of
    // the faces from `firstTriangle` on: for displaced surfaces with no closed-form normal.
    // Vertices whose faces cancel out keep the normal they had.
    void smoothNormals(uint32_t firstVertex, size_t firstTriangle)
    {
        auto& P = m_scene.positions;
        auto& N = m_scene.normals;
        std::vector<glm::vec3> acc(P.size() - firstVertex, glm::vec3(0.0f));
        for (size_t i = firstTriangle; i < m_scene.triangles.size(); ++i) {
            const glm::uvec3& t = m_scene.triangles[i];
            glm::vec3 g = glm::cross(P[t.y] - P[t.x], P[t.z] - P[t.x]);
            for (int k = 0; k < 3; ++k)
                if (t[k] >= firstVertex) acc[t[k] - firstVertex] += g;
        }
        for (size_t v = 0; v < acc.size(); ++v) {
            float len = glm::length(acc[v]);
            if (len > 0.0f && std::isfinite(len)) N[firstVertex + v] = acc[v] / len;
        }
    }

private:
    Scene& m_scene;
};

// Shared argument check of the make* entry points.
void checkTarget(uint64_t targetTriangles, const char* who);

inline std::string sceneName(const char* kind, uint64_t target, uint64_t seed)
{
    return std::string("proc_") + kind + "_" + std::to_string(target) + "_s" + std::to_string(seed);
}

} // namespace grug::proc
