// Outdoor procedural scenes: the fBm terrain and the instanced forest.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "procedural/Procedural.h"
#include "procedural/ProceduralKit.h"

namespace grug {

namespace {

using namespace proc;

// ---- terrain ----------------------------------------------------------------------

constexpr float kTerrainHalf = 50.0f;   // x and z in [-50, 50] whatever the resolution
constexpr float kTerrainHeight = 16.0f; // fBm amplitude
constexpr float kTerrainWavelength = 35.0f;
constexpr int kTerrainOctaves = 8; // finest wavelength ~0.25 units

// ---- forest -----------------------------------------------------------------------

constexpr uint32_t kTrunkSides = 8;
constexpr uint32_t kConeSlices = 16;
constexpr uint32_t kConeRings = 3;
constexpr uint64_t kMinGroundTriangles = 8; // 2x2 cells
constexpr float kAreaPerTree = 9.0f;        // keeps density constant as N grows

// The tree template, in its own frame: base at the origin, y up. part 0 = trunk, 1 = canopy.
struct TreeMesh {
    std::vector<glm::vec3> positions, normals;
    std::vector<glm::uvec3> triangles;
    std::vector<uint8_t> part;
};

TreeMesh makeTreeMesh()
{
    Scene tmp;
    MeshBuilder mb(tmp);
    tmp.materials.resize(2);
    // Trunk: open cylinder (its ends are hidden in the ground and the canopy).
    const float trunkR = 0.14f, trunkH = 0.9f;
    for (uint32_t s = 0; s < kTrunkSides; ++s) {
        float a = 2.0f * kPi * float(s) / float(kTrunkSides);
        glm::vec3 n(std::cos(a), 0.0f, std::sin(a));
        mb.vertex(trunkR * n, n);
        mb.vertex(trunkR * n + glm::vec3(0.0f, trunkH, 0.0f), n);
    }
    for (uint32_t s = 0; s < kTrunkSides; ++s) {
        uint32_t s1 = (s + 1) % kTrunkSides;
        mb.quad(2 * s, 2 * s1, 2 * s1 + 1, 2 * s + 1, 0);
    }
    // Canopy: three stacked cones, each with rings up its side, a tip fan and a base cap.
    struct Cone {
        float base, height, radius;
    };
    const Cone cones[] = {{0.6f, 1.2f, 1.0f}, {1.1f, 1.0f, 0.8f}, {1.6f, 0.9f, 0.6f}};
    for (const Cone& c : cones) {
        const float slant = std::sqrt(c.height * c.height + c.radius * c.radius);
        const uint32_t first = mb.vertexCount();
        for (uint32_t k = 0; k < kConeRings; ++k) {
            float f = float(k) / float(kConeRings);
            for (uint32_t s = 0; s < kConeSlices; ++s) {
                float a = 2.0f * kPi * float(s) / float(kConeSlices);
                glm::vec3 radial(std::cos(a), 0.0f, std::sin(a));
                glm::vec3 n = (c.height * radial + glm::vec3(0.0f, c.radius, 0.0f)) / slant;
                glm::vec3 lift(0.0f, c.base + c.height * f, 0.0f);
                mb.vertex(c.radius * (1.0f - f) * radial + lift, n);
            }
        }
        uint32_t apex = mb.vertex({0.0f, c.base + c.height, 0.0f}, {0.0f, 1.0f, 0.0f});
        auto ring = [&](uint32_t k, uint32_t s) { return first + k * kConeSlices + s % kConeSlices; };
        for (uint32_t s = 0; s < kConeSlices; ++s) {
            for (uint32_t k = 0; k + 1 < kConeRings; ++k)
                mb.quad(ring(k, s), ring(k, s + 1), ring(k + 1, s + 1), ring(k + 1, s), 1);
            mb.triangle(ring(kConeRings - 1, s), ring(kConeRings - 1, s + 1), apex, 1);
        }
        // Base cap: own vertices, since its normal (down) differs from the side's.
        const glm::vec3 down(0.0f, -1.0f, 0.0f);
        uint32_t center = mb.vertex({0.0f, c.base, 0.0f}, down);
        const uint32_t capFirst = mb.vertexCount();
        for (uint32_t s = 0; s < kConeSlices; ++s) {
            float a = 2.0f * kPi * float(s) / float(kConeSlices);
            mb.vertex({c.radius * std::cos(a), c.base, c.radius * std::sin(a)}, down);
        }
        for (uint32_t s = 0; s < kConeSlices; ++s)
            mb.triangle(center, capFirst + s, capFirst + (s + 1) % kConeSlices, 1);
    }
    TreeMesh t;
    t.positions = std::move(tmp.positions);
    t.normals = std::move(tmp.normals);
    t.triangles = std::move(tmp.triangles);
    t.part.assign(tmp.triMaterial.begin(), tmp.triMaterial.end());
    return t;
}

// A flat grid of cols x rows cells over [-half, half]^2 at y = 0, facing up.
void addGround(MeshBuilder& mb, float half, uint32_t cols, uint32_t rows, uint32_t mat)
{
    mb.reserve(uint64_t(cols + 1) * (rows + 1), 2ull * cols * rows);
    const uint32_t first = mb.vertexCount();
    const glm::vec3 up(0.0f, 1.0f, 0.0f);
    for (uint32_t j = 0; j <= rows; ++j)
        for (uint32_t i = 0; i <= cols; ++i)
            mb.vertex(
                {-half + 2.0f * half * float(i) / float(cols), 0.0f, -half + 2.0f * half * float(j) / float(rows)}, up);
    for (uint32_t j = 0; j < rows; ++j)
        for (uint32_t i = 0; i < cols; ++i) {
            uint32_t a = first + j * (cols + 1) + i;
            mb.quad(a, a + 1, a + cols + 2, a + cols + 1, mat);
        }
}

// Grid shape with about `triangles` triangles (2 per cell), as square as it gets.
void gridFor(uint64_t triangles, uint32_t& cols, uint32_t& rows)
{
    double cells = std::max(1.0, double(triangles) / 2.0);
    cols = std::max<uint32_t>(1, uint32_t(std::round(std::sqrt(cells))));
    rows = std::max<uint32_t>(1, uint32_t(std::round(cells / cols)));
}

} // namespace

Scene makeTerrain(uint64_t targetTriangles, uint64_t seed)
{
    checkTarget(targetTriangles, "makeTerrain");
    Scene scene;
    scene.name = sceneName("terrain", targetTriangles, seed);
    MeshBuilder mb(scene);
    Rng rng(seed);
    const uint64_t noiseSeed = rng.next();

    const uint32_t matGrass = mb.material(diffuse("grass", {0.25f, 0.45f, 0.15f}));
    const uint32_t matRock = mb.material(diffuse("rock", {0.45f, 0.42f, 0.4f}));
    const uint32_t matSnow = mb.material(diffuse("snow", {0.92f, 0.93f, 0.95f}));

    uint32_t cols = 0, rows = 0;
    gridFor(targetTriangles, cols, rows);
    const float dx = 2.0f * kTerrainHalf / float(cols), dz = 2.0f * kTerrainHalf / float(rows);
    const uint32_t stride = cols + 1;

    // Heights first: the normals need neighbours, and the material bands need the range.
    std::vector<float> height(uint64_t(stride) * (rows + 1));
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    double sum = 0.0;
    for (uint32_t j = 0; j <= rows; ++j)
        for (uint32_t i = 0; i <= cols; ++i) {
            float x = -kTerrainHalf + dx * float(i), z = -kTerrainHalf + dz * float(j);
            float y = kTerrainHeight * fbm2(noiseSeed, x / kTerrainWavelength, z / kTerrainWavelength, kTerrainOctaves);
            height[uint64_t(j) * stride + i] = y;
            lo = std::min(lo, y);
            hi = std::max(hi, y);
            sum += y;
        }
    auto H = [&](uint32_t i, uint32_t j) { return height[uint64_t(j) * stride + i]; };

    mb.reserve(height.size(), 2ull * cols * rows);
    for (uint32_t j = 0; j <= rows; ++j)
        for (uint32_t i = 0; i <= cols; ++i) {
            // Central differences (one-sided at the border) of the height grid.
            uint32_t i0 = i > 0 ? i - 1 : i, i1 = i < cols ? i + 1 : i;
            uint32_t j0 = j > 0 ? j - 1 : j, j1 = j < rows ? j + 1 : j;
            float sx = (H(i1, j) - H(i0, j)) / (dx * float(i1 - i0));
            float sz = (H(i, j1) - H(i, j0)) / (dz * float(j1 - j0));
            mb.vertex({-kTerrainHalf + dx * float(i), H(i, j), -kTerrainHalf + dz * float(j)},
                      glm::normalize(glm::vec3(-sx, 1.0f, -sz)));
        }
    const float span = std::max(hi - lo, 1e-6f);
    auto materialOf = [&](uint32_t a, uint32_t b, uint32_t c) {
        const auto& P = scene.positions;
        float t = ((P[a].y + P[b].y + P[c].y) / 3.0f - lo) / span;
        glm::vec3 g = glm::normalize(glm::cross(P[b] - P[a], P[c] - P[a]));
        if (t > 0.78f) return matSnow;
        if (t > 0.55f || std::abs(g.y) < 0.8f) return matRock; // high or steep
        return matGrass;
    };
    for (uint32_t j = 0; j < rows; ++j)
        for (uint32_t i = 0; i < cols; ++i) {
            uint32_t a = j * stride + i, b = a + 1, c = a + stride + 1, d = a + stride;
            mb.triangle(a, b, c, materialOf(a, b, c));
            mb.triangle(a, c, d, materialOf(a, c, d));
        }

    Light sun;
    sun.name = "sun";
    sun.type = LightType::Directional;
    float azimuth = rng.uniform(0.0f, 2.0f * kPi);
    sun.direction = glm::normalize(glm::vec3(std::cos(azimuth) * 0.6f, -0.8f, std::sin(azimuth) * 0.6f));
    sun.color = {1.0f, 0.96f, 0.9f};
    sun.intensity = 4.0f;
    scene.lights.push_back(sun);

    const float mean = float(sum / double(height.size()));
    scene.cameras.push_back(
        lookAt("terrain_camera", {0.0f, hi + 22.0f, kTerrainHalf + 18.0f}, {0.0f, mean, -0.1f * kTerrainHalf}, 0.9f));
    return scene;
}

Scene makeForest(uint64_t targetTriangles, uint64_t seed)
{
    checkTarget(targetTriangles, "makeForest");
    Scene scene;
    scene.name = sceneName("forest", targetTriangles, seed);
    MeshBuilder mb(scene);
    Rng rng(seed);

    const uint32_t matGround = mb.material(diffuse("ground", {0.35f, 0.3f, 0.2f}));
    const uint32_t matBark = mb.material(diffuse("bark", {0.35f, 0.22f, 0.12f}));
    const uint32_t matLeaves[2] = {mb.material(diffuse("leaves_dark", {0.1f, 0.35f, 0.12f})),
                                   mb.material(diffuse("leaves_light", {0.2f, 0.45f, 0.1f}))};

    // Whole trees first, then the ground grid soaks up the remainder: the total then misses
    // the target by at most one grid row instead of half a tree.
    const TreeMesh tree = makeTreeMesh();
    const uint64_t treeTris = tree.triangles.size();
    const uint64_t forTrees = targetTriangles > kMinGroundTriangles ? targetTriangles - kMinGroundTriangles : 0;
    const uint64_t trees = std::max<uint64_t>(1, forTrees / treeTris);
    const uint64_t treeTotal = trees * treeTris;
    const uint64_t groundBudget =
        std::max<uint64_t>(kMinGroundTriangles, targetTriangles > treeTotal ? targetTriangles - treeTotal : 0);

    const float half = 0.5f * std::sqrt(kAreaPerTree * float(trees)) + 4.0f;
    uint32_t cols = 0, rows = 0;
    gridFor(groundBudget, cols, rows);
    addGround(mb, half, cols, rows, matGround);

    mb.reserve(trees * tree.positions.size(), trees * treeTris);
    for (uint64_t n = 0; n < trees; ++n) {
        const float px = rng.uniform(-half + 1.0f, half - 1.0f);
        const float pz = rng.uniform(-half + 1.0f, half - 1.0f);
        const float angle = rng.uniform(0.0f, 2.0f * kPi);
        const float scale = rng.uniform(0.7f, 1.4f);
        const uint32_t leaves = matLeaves[rng.next() & 1];
        const float c = std::cos(angle), s = std::sin(angle);
        auto rotate = [&](const glm::vec3& v) { return glm::vec3(c * v.x + s * v.z, v.y, -s * v.x + c * v.z); };
        const glm::vec3 at(px, 0.0f, pz);
        const uint32_t first = mb.vertexCount();
        for (size_t v = 0; v < tree.positions.size(); ++v)
            mb.vertex(at + scale * rotate(tree.positions[v]), rotate(tree.normals[v]));
        // A rotation and a positive scale keep the template's winding.
        for (size_t t = 0; t < tree.triangles.size(); ++t) {
            const glm::uvec3& tri = tree.triangles[t];
            mb.rawTriangle(first + tri.x, first + tri.y, first + tri.z, tree.part[t] ? leaves : matBark);
        }
    }

    scene.cameras.push_back(
        lookAt("forest_camera", {0.0f, 0.45f * half + 3.0f, 1.25f * half + 4.0f}, {0.0f, 0.5f, -0.1f * half}, 0.9f));
    return scene;
}

} // namespace grug
