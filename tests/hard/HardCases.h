// The adversarial unit-cube scene and the ray families of the hard cases, shared by
// the functional files and the timed one (hard_timed.cpp).
#pragma once

#include "HardSupport.h"

namespace grug::hard {

// ---- Scenes ----------------------------------------------------------------------

// A closed fan: `ring` vertices around `center` in the plane spanned by e1, e2, every
// triangle sharing the center and its two ring edges with its neighbours (an indexed
// mesh, so shared vertices are bit-identical, which is what watertightness needs).
inline void addFan(Scene& s, glm::vec3 center, glm::vec3 e1, glm::vec3 e2, int ring)
{
    const uint32_t c = uint32_t(s.positions.size());
    s.positions.push_back(center);
    for (int i = 0; i < ring; ++i) {
        const float a = 6.2831853f * float(i) / float(ring);
        s.positions.push_back(center + std::cos(a) * e1 + std::sin(a) * e2);
    }
    for (int i = 0; i < ring; ++i) {
        s.triangles.push_back({c, c + 1 + uint32_t(i), c + 1 + uint32_t((i + 1) % ring)});
        s.triMaterial.push_back(0);
    }
}

inline void addQuad(Scene& s, glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d)
{
    const uint32_t i = uint32_t(s.positions.size());
    s.positions.insert(s.positions.end(), {a, b, c, d});
    s.triangles.push_back({i, i + 1, i + 2});
    s.triangles.push_back({i, i + 2, i + 3});
    s.triMaterial.insert(s.triMaterial.end(), {0, 0});
}

// The adversarial scene, bounds exactly [0,1]^3 so that the grid is the unit cube
// and every cell plane c / 2^k is an exact float: a floor on the grid's min face,
// triangles on the three max faces meeting at the max corner, a floor on the plane
// z = 0.5, a fold whose shared edge lies in x = 0.5 (one face each side), a triangle
// lying in x = 0.5, closed fans around the grid corner (0.25, 0.75, 0.25) and the
// grid edge point (0.8, 0.75, 0.75), and a small seeded soup.
// Tiny triangles on four edges of the unit cube (never at a corner or on a main
// diagonal, so no diagonal through a grid corner meets them) making the scene bounds
// exactly [0,1]^3.
inline void addUnitBounds(Scene& s)
{
    test::addTriangle(s, {0, 0.3f, 0}, {0, 0.32f, 0}, {0, 0.3f, 0.02f});
    test::addTriangle(s, {0.3f, 0, 0.6f}, {0.32f, 0, 0.6f}, {0.3f, 0, 0.62f});
    test::addTriangle(s, {1, 0.7f, 1}, {1, 0.68f, 1}, {1, 0.7f, 0.98f});
    test::addTriangle(s, {0.7f, 1, 0.4f}, {0.68f, 1, 0.4f}, {0.7f, 1, 0.42f});
}

inline Scene hardScene(size_t soup = 200, uint64_t seed = 7)
{
    Scene s = test::emptyScene("hard");
    addQuad(s, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0});
    test::addTriangle(s, {0, 0, 0}, {0, 0.5f, 0}, {0, 0, 0.5f});
    test::addTriangle(s, {1, 0.5f, 0.5f}, {1, 1, 0.5f}, {1, 1, 1});
    test::addTriangle(s, {0.5f, 1, 0.5f}, {1, 1, 1}, {0.5f, 1, 1});
    test::addTriangle(s, {0.5f, 0.5f, 1}, {1, 0.5f, 1}, {1, 1, 1});
    addQuad(s, {0.25f, 0.25f, 0.5f}, {0.75f, 0.25f, 0.5f}, {0.75f, 0.75f, 0.5f}, {0.25f, 0.75f, 0.5f});
    {
        const uint32_t i = uint32_t(s.positions.size());
        s.positions.insert(s.positions.end(),
                           {{0.5f, 0.1f, 0.7f}, {0.5f, 0.4f, 0.7f}, {0.3f, 0.25f, 0.9f}, {0.7f, 0.25f, 0.9f}});
        s.triangles.push_back({i, i + 1, i + 2});
        s.triangles.push_back({i + 1, i, i + 3});
        s.triMaterial.insert(s.triMaterial.end(), {0, 0});
    }
    test::addTriangle(s, {0.5f, 0.6f, 0.6f}, {0.5f, 0.9f, 0.6f}, {0.5f, 0.75f, 0.9f});
    addFan(s, {0.25f, 0.75f, 0.25f}, glm::vec3(0.08f, -0.08f, 0) * 0.7071f, glm::vec3(0.04f, 0.04f, -0.08f) * 0.8165f,
           6);
    addFan(s, {0.8f, 0.75f, 0.75f}, {0, 0.1f, 0}, {0, 0, 0.1f}, 4);
    test::Rng r(seed);
    for (size_t k = 0; k < soup; ++k) {
        const glm::vec3 c(r.range(0.1f, 0.9f), r.range(0.1f, 0.9f), r.range(0.1f, 0.9f));
        auto j = [&] { return c + 0.05f * glm::vec3(r.range(-1, 1), r.range(-1, 1), r.range(-1, 1)); };
        test::addTriangle(s, j(), j(), j());
    }
    return s;
}

// ---- Ray families ----------------------------------------------------------------

inline glm::vec3 randomUnit(test::Rng& r)
{
    for (;;) {
        const glm::vec3 d(r.range(-1, 1), r.range(-1, 1), r.range(-1, 1));
        const float l = glm::length(d);
        if (l > 0.1f && l <= 1.0f) return d / l;
    }
}

// Rays lying in planes (a, p): origin in the plane, direction component a exactly +0 or
// -0; half random, half aimed at scene vertices that lie in the plane.
inline std::vector<Ray> planeRays(const Scene& s, const std::vector<std::pair<int, float>>& planes, size_t n,
                                  uint64_t seed)
{
    std::vector<Ray> out = test::inPlaneRays(s, planes, n / 2, seed);
    test::Rng r(seed + 1);
    for (size_t k = 0; k < 4 * n && out.size() < n && !planes.empty(); ++k) {
        const auto& [a, p] = planes[r.below(uint32_t(planes.size()))];
        const glm::vec3 v = s.positions[r.below(uint32_t(s.positions.size()))];
        if (v[a] != p) continue;
        Ray ray;
        ray.o = glm::vec3(r.range(-0.2f, 1.2f), r.range(-0.2f, 1.2f), r.range(-0.2f, 1.2f));
        ray.o[a] = p;
        ray.d = v - ray.o;
        ray.d[a] = r.below(2) ? 0.0f : -0.0f;
        if (ray.d == glm::vec3(0)) continue;
        out.push_back(ray);
    }
    return out;
}

// Rays along grid edge lines: two components exactly (+/-)0, the origin on the line.
inline std::vector<Ray> edgeLineRays(const GridSpace& g, size_t n, uint64_t seed)
{
    std::vector<Ray> out;
    test::Rng r(seed);
    std::vector<float> planes[3];
    for (int a = 0; a < 3; ++a) planes[a] = gridPlanes(g, a, true);
    for (size_t k = 0; k < n; ++k) {
        const int a = int(r.below(3)), b = (a + 1) % 3, c = (a + 2) % 3;
        Ray ray;
        ray.o[a] = r.range(-0.5f, 1.5f);
        ray.o[b] = planes[b][r.below(uint32_t(planes[b].size()))];
        ray.o[c] = planes[c][r.below(uint32_t(planes[c].size()))];
        ray.d = glm::vec3(r.below(2) ? 0.0f : -0.0f, r.below(2) ? 0.0f : -0.0f, r.below(2) ? 0.0f : -0.0f);
        ray.d[a] = r.below(2) ? 1.0f : -1.0f;
        out.push_back(ray);
    }
    return out;
}

// Every +0/-0 sign combination of the zero direction components of a ray.
inline std::vector<Ray> signedZeroVariants(const Ray& r)
{
    std::vector<int> zeros;
    for (int a = 0; a < 3; ++a)
        if (r.d[a] == 0.0f) zeros.push_back(a);
    std::vector<Ray> out;
    for (uint32_t m = 0; m < (1u << zeros.size()); ++m) {
        Ray v = r;
        for (size_t i = 0; i < zeros.size(); ++i) v.d[zeros[i]] = (m >> i) & 1u ? -0.0f : 0.0f;
        out.push_back(v);
    }
    return out;
}

// Directions with denormal components (+/-1e-40), from origins on cell planes and edges.
inline std::vector<Ray> denormalRays(size_t n, uint64_t seed)
{
    const float dn = 1e-40f;
    const glm::vec3 dirs[] = {{1, dn, 0},     {dn, -dn, 1},      {-1, dn, -dn}, {dn, dn, dn},
                              {-dn, dn, -dn}, {0.6f, -0.8f, dn}, {dn, 1, 0},    {-dn, -1, dn}};
    test::Rng r(seed);
    std::vector<Ray> out;
    const float planes[] = {0.0f, 0.25f, 0.5f, 0.75f, 1.0f};
    for (size_t k = 0; k < n; ++k) {
        Ray ray;
        for (int a = 0; a < 3; ++a) ray.o[a] = r.below(2) ? planes[r.below(5)] : r.range(-0.2f, 1.2f);
        ray.d = dirs[k % (sizeof dirs / sizeof dirs[0])];
        out.push_back(ray);
    }
    return out;
}

// Rays with NaN or infinity somewhere (invalid: a clean miss without reads), the zero
// direction, tmin > tmax, and the valid but extreme intervals [-inf, inf], [inf, inf],
// [-inf, -inf] (these must agree with brute force and end).
inline std::vector<Ray> nonFiniteRays()
{
    std::vector<Ray> out;
    Ray base;
    base.o = {0.3f, 0.4f, -0.5f};
    base.d = {0.1f, 0.2f, 1.0f};
    for (int a = 0; a < 3; ++a)
        for (float bad : {kNaN, kInf, -kInf}) {
            Ray r = base;
            r.o[a] = bad;
            out.push_back(r);
            r = base;
            r.d[a] = bad;
            out.push_back(r);
        }
    const std::pair<float, float> intervals[] = {{kNaN, kInf},   {0.0f, kNaN},  {kNaN, kNaN},  {2.0f, 1.0f},
                                                 {0.0f, -kInf},  {kInf, -kInf}, {-kInf, kInf}, {kInf, kInf},
                                                 {-kInf, -kInf}, {-kInf, 0.5f}, {0.7f, kInf}};
    for (const auto& [t0, t1] : intervals) {
        Ray r = base;
        r.tmin = t0;
        r.tmax = t1;
        out.push_back(r);
        r.o = {0.5f, 0.5f, 0.5f}; // inside, on cell planes of every grid
        out.push_back(r);
    }
    for (glm::vec3 z : {glm::vec3(0.0f), glm::vec3(-0.0f), glm::vec3(0.0f, -0.0f, 0.0f)}) {
        Ray r = base;
        r.d = z;
        out.push_back(r);
    }
    return out;
}

// Rays that miss the grid box [0,1]^3 entirely (no lookup), including rays parallel to
// a face one ulp outside it, and rays touching the box only at a corner or lying in a face.
inline std::vector<Ray> boxEdgeRays()
{
    std::vector<Ray> out;
    auto add = [&](glm::vec3 o, glm::vec3 d) {
        Ray r;
        r.o = o;
        r.d = d;
        out.push_back(r);
    };
    add({2, 2, 2}, {1, 0.1f, 0.2f});            // pointing away
    add({-1, 0.5f, 0.5f}, {0, 1, 0});           // parallel, beside the box
    add({up(1.0f), 0.5f, -1}, {0, 0, 1});       // parallel to the x = 1 face, 1 ulp outside
    add({down(0.0f), 0.5f, -1}, {0, 0.2f, 1});  // parallel to the x = 0 face, 1 ulp outside
    add({0.5f, up(1.0f), up(1.0f)}, {1, 0, 0}); // beside the max edge
    add({2, 2, 0.5f}, {1, -1, 0});              // passes by, beyond the corner
    add({-1, -1, 3}, {-0.1f, -0.1f, 1});        // away again
    add({2, 2, 2}, {-1, -1, -1});               // enters exactly at the corner (1,1,1)
    add({-1, -1, -1}, {1, 1, 1});               // enters exactly at the corner (0,0,0)
    add({2, 0, 2}, {-1, 0, -1});                // along the diagonal of the y = 0 face, from its corner
    add({3, 2, 1}, {-1, -1, 0});                // touches the box only at the edge x = y = 1
    add({2, 1, 0}, {-1, 0, 1});                 // tangent: in the y = 1 face plane, crosses it
    add({1, -1, 0.75f}, {0, 1, 0});             // in the x = 1 face plane, along the face
    add({-1, 1, 1}, {1, 0, 0});                 // along the max edge y = z = 1
    add({1.5f, 0.5f, 0.5f}, {-1, 0, 0});        // enters at the max face x = 1
    add({1.5f, 1.5f, 0.25f}, {-1, -1, 0});      // enters at the max edge x = y = 1
    return out;
}

// Spawned rays from brute-force hit points of `primaries`: (a) continuations along the
// same ray with tmin just past the hit (the start cell is at o + tmin d); (b) new
// directions from the hit point itself with tmin a few ulps of the point's magnitude
// per unit direction; (c) the same from the point offset along the normal (robust
// origins). Returns the spawned rays and, per ray, the triangle spawned from.
inline std::vector<Ray> spawnedRays(const Scene& s, const std::vector<Ray>& primaries, uint64_t seed,
                                    std::vector<int32_t>* from = nullptr)
{
    std::vector<Ray> out;
    test::Rng r(seed);
    for (const Ray& p : primaries) {
        const Hit h = bruteForce(s, p);
        if (!h.valid()) continue;
        const auto& tri = s.triangles[size_t(h.prim)];
        const glm::vec3 v0 = s.positions[tri[0]], v1 = s.positions[tri[1]], v2 = s.positions[tri[2]];
        glm::vec3 n = glm::cross(v1 - v0, v2 - v0);
        if (!(glm::length(n) > 0.0f)) continue;
        n = glm::normalize(n);
        if (glm::dot(n, p.d) > 0.0f) n = -n; // the side the primary came from
        const glm::vec3 x = (1.0f - h.u - h.v) * v0 + h.u * v1 + h.v * v2;
        const float mag = std::max(std::max(std::abs(x.x), std::abs(x.y)), std::max(std::abs(x.z), 1e-3f));
        const float eps = 64.0f * mag * std::numeric_limits<float>::epsilon();

        Ray c = p; // (a)
        c.tmin = h.t + std::max(8.0f * std::numeric_limits<float>::epsilon() * h.t, eps / glm::length(p.d));
        out.push_back(c);
        if (from) from->push_back(h.prim);

        glm::vec3 d = randomUnit(r); // (b): leave on the incoming side
        if (glm::dot(d, n) < 0.2f) d = glm::normalize(d + (0.2f - glm::dot(d, n) + 0.3f) * n);
        Ray b;
        b.o = x;
        b.d = d;
        b.tmin = eps / glm::dot(d, n); // enough to clear the plane the point may be a few ulps behind
        out.push_back(b);
        if (from) from->push_back(h.prim);

        Ray o; // (c)
        o.o = x + eps * n;
        o.d = d;
        out.push_back(o);
        if (from) from->push_back(h.prim);
    }
    return out;
}

} // namespace grug::hard
