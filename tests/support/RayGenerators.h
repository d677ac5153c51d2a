// Seeded ray generators for property tests: random rays, and adversarial rays
// aimed at vertices and edges, along axes and through split planes.
#pragma once

#include <cstdint>
#include <vector>

#include "geometry/Ray.h"
#include "geometry/Scene.h"

namespace grug::test {

class Rng {
public:
    explicit Rng(uint64_t seed) : m_s(seed * 0x9E3779B97F4A7C15ull + 1) {}
    uint64_t next()
    {
        uint64_t z = (m_s += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    float uniform() { return float(next() >> 40) * (1.0f / 16777216.0f); } // [0,1)
    float range(float a, float b) { return a + (b - a) * uniform(); }
    uint32_t below(uint32_t n) { return uint32_t(next() % n); }

private:
    uint64_t m_s;
};

// Origins in the scene box grown by 20 %, uniformly random directions.
std::vector<Ray> randomRays(const Scene& s, size_t n, uint64_t seed);
// Rays from random origins aimed exactly at vertices, edge midpoints and edge
// points of random triangles; plus axis-aligned and grazing directions.
std::vector<Ray> adversarialRays(const Scene& s, size_t n, uint64_t seed);
// Rays lying in the given axis-aligned planes (direction component exactly 0 on
// that axis), with origins on the plane.
std::vector<Ray> inPlaneRays(const Scene& s, const std::vector<std::pair<int, float>>& planes, size_t n, uint64_t seed);

} // namespace grug::test
