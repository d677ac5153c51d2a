// Seeded adversarial property tests for both schemes: rays aimed at vertices and edges,
// rays lying in grid planes and along grid edge lines, and rays spawned from surfaces
// with robust origin offsets, on a random soup, a quad grid whose edges lie on cell
// planes and a procedural room, across the grid/bits/threshold sweep. Expected: every
// ray equals brute force (closest hit bit for bit, any-hit hit/miss).
#include "HardCases.h"
#include "procedural/Procedural.h"

using namespace grug;
using namespace grug::hard;

namespace {

struct NamedScene {
    const char* name;
    Scene scene;
};

std::vector<NamedScene> propertyScenes()
{
    std::vector<NamedScene> out;
    out.push_back({"soup", test::randomSoup(600, 31)});
    out.push_back({"quad grid", test::quadGrid(16, 16)});
    out.push_back({"room", makeProcedural("proc:room:1500:3")});
    return out;
}

// In-plane rays on the cell planes of one grid (up to 16 planes per axis).
std::vector<Ray> gridPlaneRays(const Scene& s, const GridSpace& g, size_t n, uint64_t seed)
{
    std::vector<std::pair<int, float>> planes;
    for (int a = 0; a < 3; ++a) {
        const std::vector<float> p = gridPlanes(g, a, true);
        for (size_t i = 0; i < p.size(); i += 1 + p.size() / 16) planes.push_back({a, p[i]});
    }
    return test::inPlaneRays(s, planes, n, seed);
}

// Grid edge lines of g mapped into the scene's grid box (edgeLineRays assumes [0,1]).
std::vector<Ray> sceneEdgeLineRays(const GridSpace& g, size_t n, uint64_t seed)
{
    const AabbD wb = g.worldBox();
    std::vector<Ray> out = edgeLineRays(g, n, seed);
    test::Rng rng(seed + 7);
    for (Ray& r : out)
        for (int a = 0; a < 3; ++a)
            if (r.d[a] != 0.0f) r.o[a] = float(wb.lo[a] + (wb.hi[a] - wb.lo[a]) * double(rng.range(-0.2f, 1.2f)));
    return out;
}

} // namespace

// Rays from random origins aimed exactly at vertices, edge midpoints, points on edges and
// centroids, and axis-aligned rays through them (tests/support adversarialRays).
TEST(Properties, RaysAimedAtVerticesAndEdges)
{
    uint64_t seed = 1000;
    for (const NamedScene& ns : propertyScenes())
        expectAllMatch(std::string("property vertices/edges ") + ns.name, ns.scene,
                       test::adversarialRays(ns.scene, 800, seed++));
}

// Rays lying in the grid's cell planes (a +/-0 component, the origin on the plane) and
// along its edge lines (two +/-0 components), for each grid case's own planes.
TEST(Properties, RaysAlongGridPlanesAndEdgeLines)
{
    uint64_t seed = 2000;
    for (const NamedScene& ns : propertyScenes()) {
        std::vector<Ray> kdRays;
        for (const GridCase& gc : standardGrids()) {
            const auto b = buildGrugImage(ns.scene, gc);
            const GridSpace g = b->img.constants.grid();
            std::vector<Ray> rays = gridPlaneRays(ns.scene, g, 300, seed++);
            const auto lines = sceneEdgeLineRays(g, 100, seed++);
            rays.insert(rays.end(), lines.begin(), lines.end());
            expectMatchesBruteForce(std::string("property grid planes ") + ns.name, ns.scene, *b, rays);
            kdRays.insert(kdRays.end(), rays.begin(), rays.begin() + 100);
        }
        expectMatchesBruteForce(std::string("property grid planes ") + ns.name, ns.scene, *buildKdImage(ns.scene),
                                kdRays);
    }
}

// Rays spawned from the hit points of random and adversarial primaries: continuations
// with tmin past the hit, new directions with a few-ulp tmin, and normal-offset origins.
TEST(Properties, RaysSpawnedFromSurfacesWithRobustOffsets)
{
    uint64_t seed = 3000;
    for (const NamedScene& ns : propertyScenes()) {
        std::vector<Ray> prim = test::randomRays(ns.scene, 200, seed++);
        const auto adv = test::adversarialRays(ns.scene, 200, seed++);
        prim.insert(prim.end(), adv.begin(), adv.end());
        expectAllMatch(std::string("property spawned ") + ns.name, ns.scene, spawnedRays(ns.scene, prim, seed++));
    }
}
