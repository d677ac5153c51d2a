// Unit tests of the triangle-box clipper and the SAH kd builder: clipping cases, the
// no-triangle-lost leaf invariant on random, clustered, axis-aligned, duplicate, planar and
// degenerate inputs, depth bounds, float-exact splits, determinism and stats consistency.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <random>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "accel/Clip.h"
#include "accel/KdBuilder.h"

namespace grug {
namespace {

using glm::dvec3;
using glm::vec3;

// --- scenes -------------------------------------------------------------------------

// One triangle per three vertices; every triangle has its own vertices.
Scene makeScene(const std::vector<vec3>& verts)
{
    Scene s;
    s.name = "kd-test";
    s.positions = verts;
    for (uint32_t i = 0; i + 2 < verts.size(); i += 3) s.triangles.push_back({i, i + 1, i + 2});
    s.triMaterial.assign(s.triangles.size(), 0);
    s.materials.resize(1);
    s.validate("kd-test");
    return s;
}

std::vector<uint32_t> allPrims(const Scene& s)
{
    std::vector<uint32_t> p(s.triangles.size());
    std::iota(p.begin(), p.end(), 0u);
    return p;
}

// Small and medium triangles in [0,10]^3, plus (every bigEvery-th) some spanning the cube.
Scene randomSoup(size_t n, uint32_t seed, float size = 0.5f, size_t bigEvery = 200)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> pos(0.0f, 10.0f), off(-size, size), big(0.0f, 10.0f);
    std::vector<vec3> v;
    for (size_t i = 0; i < n; ++i) {
        if (bigEvery && i % bigEvery == 7) {
            for (int k = 0; k < 3; ++k) v.push_back({big(rng), big(rng), big(rng)});
            continue;
        }
        vec3 c{pos(rng), pos(rng), pos(rng)};
        for (int k = 0; k < 3; ++k) v.push_back(c + vec3{off(rng), off(rng), off(rng)});
    }
    return makeScene(v);
}

// Dense gaussian clusters of tiny triangles in a mostly empty volume.
Scene clustered(size_t n, uint32_t seed)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-50.0f, 50.0f), off(-0.05f, 0.05f);
    std::normal_distribution<float> g(0.0f, 0.3f);
    vec3 centers[5];
    for (auto& c : centers) c = {u(rng), u(rng), u(rng)};
    std::vector<vec3> v;
    for (size_t i = 0; i < n; ++i) {
        vec3 c = centers[i % 5] + vec3{g(rng), g(rng), g(rng)};
        for (int k = 0; k < 3; ++k) v.push_back(c + vec3{off(rng), off(rng), off(rng)});
    }
    return makeScene(v);
}

void addQuad(std::vector<vec3>& v, vec3 o, vec3 du, vec3 dv)
{
    v.insert(v.end(), {o, o + du, o + du + dv});
    v.insert(v.end(), {o, o + du + dv, o + dv});
}

// Axis-aligned unit-cell walls on a non-dyadic lattice (0.1 spacing): many triangles lie
// exactly in candidate split planes and touch them with their edges.
Scene quadGrid(int cells)
{
    const float h = 0.1f;
    std::vector<vec3> v;
    for (int i = 0; i < cells; ++i)
        for (int j = 0; j < cells; ++j)
            for (int k = 0; k <= cells; k += 2) {
                vec3 o{float(i) * h, float(j) * h, float(k) * h};
                addQuad(v, o, {h, 0, 0}, {0, h, 0});                                     // floor at z = k h
                addQuad(v, {o.z, o.x, o.y}, {0, h, 0}, {0, 0, h});                       // wall at x = k h
                if ((i + j) % 3 == 0) addQuad(v, {o.y, o.z, o.x}, {0, 0, h}, {h, 0, 0}); // y = k h
            }
    return makeScene(v);
}

Scene duplicates(size_t n)
{
    std::vector<vec3> v;
    for (size_t i = 0; i < n; ++i) v.insert(v.end(), {{0.1f, 0.2f, 0.3f}, {1.7f, 0.4f, 0.9f}, {0.5f, 1.3f, 0.2f}});
    // A couple of others so the root box is larger than the copies.
    v.insert(v.end(), {{-3, -3, -3}, {-2.5f, -3, -3}, {-3, -2.5f, -3}});
    v.insert(v.end(), {{4, 4, 4}, {4.5f, 4, 4}, {4, 4.5f, 4}});
    return makeScene(v);
}

// Every triangle in the plane z = 0.5: the root box has zero extent in z.
Scene planar(size_t n, uint32_t seed)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> pos(0.0f, 10.0f), off(-0.3f, 0.3f);
    std::vector<vec3> v;
    for (size_t i = 0; i < n; ++i) {
        vec3 c{pos(rng), pos(rng), 0.5f};
        for (int k = 0; k < 3; ++k) v.push_back(c + vec3{off(rng), off(rng), 0.0f});
    }
    return makeScene(v);
}

// Points and collinear (zero-area) triangles only.
Scene degenerate(size_t n, uint32_t seed)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> pos(0.0f, 10.0f), t(0.0f, 1.0f);
    std::vector<vec3> v;
    for (size_t i = 0; i < n; ++i) {
        vec3 a{pos(rng), pos(rng), pos(rng)};
        if (i % 2 == 0) {
            v.insert(v.end(), {a, a, a});
        } else {
            vec3 b = a + vec3{t(rng), t(rng), t(rng)};
            v.insert(v.end(), {a, b, a + 0.5f * (b - a)});
        }
    }
    return makeScene(v);
}

// --- checking -------------------------------------------------------------------------

void triVerts(const Scene& s, uint32_t t, dvec3 v[3])
{
    for (int k = 0; k < 3; ++k) v[k] = dvec3(s.positions[s.triangles[t][k]]);
}

AabbD grow(const AabbD& b, double e)
{
    return {b.lo - e, b.hi + e};
}

double maxAbs(const dvec3& p)
{
    return std::max(std::fabs(p.x), std::max(std::fabs(p.y), std::fabs(p.z)));
}

double sceneScale(const Scene& s, const AabbD& root)
{
    double m = std::max(maxAbs(root.lo), maxAbs(root.hi));
    for (const auto& p : s.positions) m = std::max(m, maxAbs(dvec3(p)));
    return m;
}

// Checks structure, depth bound, float-exact splits, the two leaf containment directions and
// stats consistency.
void checkTree(const Scene& s, const std::vector<uint32_t>& prims, const AabbD& root, const KdTree& tree,
               const KdBuildParams& p)
{
    ASSERT_FALSE(tree.nodes.empty());
    ASSERT_LT(tree.nodes.size(), size_t(1) << 30);
    const double scale = sceneScale(s, root);
    const int depthLimit = kdEffectiveMaxDepth(p, prims.size());
    ASSERT_LE(depthLimit, kMaxKdDepth);

    std::vector<AabbD> tb(s.triangles.size());
    for (uint32_t t : prims) {
        dvec3 v[3];
        triVerts(s, t, v);
        for (auto& x : v) tb[t].extend(x);
    }
    std::vector<uint8_t> inPrims(s.triangles.size(), 0);
    for (uint32_t t : prims) inPrims[t] = 1;

    std::vector<uint8_t> inLeaf(s.triangles.size(), 0);
    size_t lost = 0, spurious = 0, badSplits = 0;
    forEachKdNode(tree, [&](uint32_t index, const AabbD& box, int depth) {
        const KdNode& n = tree.nodes[index];
        if (!n.isLeaf()) {
            int a = n.axis();
            double sp = double(n.split());
            if (!(box.lo[a] < sp && sp < box.hi[a])) ++badSplits;
            return;
        }
        EXPECT_LE(depth, depthLimit);
        std::vector<uint32_t> list = kdLeafPrims(tree, n);
        EXPECT_TRUE(std::is_sorted(list.begin(), list.end()));
        EXPECT_TRUE(std::adjacent_find(list.begin(), list.end()) == list.end());
        for (uint32_t t : list) {
            ASSERT_LT(t, s.triangles.size());
            EXPECT_TRUE(inPrims[t]) << "leaf holds triangle " << t << " that was not a prim";
            inLeaf[t] = 1;
        }
        // in list => touches the (slightly grown) leaf box
        for (uint32_t t : list) {
            dvec3 v[3];
            triVerts(s, t, v);
            if (clipTriangleBounds(v[0], v[1], v[2], grow(box, 1e-7 * scale)).empty()) ++spurious;
        }
    });
    // clip non-empty => in list: walk each prim down every node whose box meets its bounds.
    for (uint32_t t : prims) {
        dvec3 v[3];
        triVerts(s, t, v);
        const AabbD filter = grow(tb[t], 1e-6 * scale);
        std::vector<std::pair<uint32_t, AabbD>> stack{{0u, tree.box}};
        while (!stack.empty()) {
            auto [index, box] = stack.back();
            stack.pop_back();
            if (!box.overlaps(filter)) continue;
            const KdNode& n = tree.nodes[index];
            if (n.isLeaf()) {
                if (clipTriangleBounds(v[0], v[1], v[2], box).empty()) continue;
                std::vector<uint32_t> list = kdLeafPrims(tree, n);
                if (!std::binary_search(list.begin(), list.end(), t)) ++lost;
                continue;
            }
            AabbD below = box, above = box;
            below.hi[n.axis()] = double(n.split());
            above.lo[n.axis()] = double(n.split());
            stack.push_back({n.aboveChild(), above});
            stack.push_back({index + 1, below});
        }
    }
    EXPECT_EQ(lost, 0u) << "triangles missing from leaves they overlap";
    EXPECT_EQ(spurious, 0u) << "triangles listed in leaves they do not touch";
    EXPECT_EQ(badSplits, 0u) << "splits not strictly inside their node's interval";
    // Every prim that overlaps the root box is somewhere.
    for (uint32_t t : prims) {
        dvec3 v[3];
        triVerts(s, t, v);
        if (!clipTriangleBounds(v[0], v[1], v[2], root).empty()) {
            EXPECT_TRUE(inLeaf[t]) << t;
        }
    }

    const KdBuildStats& st = tree.stats;
    EXPECT_EQ(st.nodes, tree.nodes.size());
    EXPECT_EQ(st.nodes, st.interiorNodes + st.leaves);
    EXPECT_EQ(st.leaves, st.interiorNodes + 1); // a full binary tree
    ASSERT_EQ(st.leafHistogram.size(), size_t(kKdHistogramBuckets));
    uint64_t leaves = 0, weighted = 0;
    for (size_t i = 0; i < st.leafHistogram.size(); ++i) {
        leaves += st.leafHistogram[i];
        weighted += i * st.leafHistogram[i];
    }
    EXPECT_EQ(leaves, st.leaves);
    EXPECT_EQ(st.emptyLeaves, st.leafHistogram[0]);
    if (st.leafHistogram.back() == 0) {
        EXPECT_EQ(weighted, st.leafRefs);
    } else {
        EXPECT_LE(weighted, st.leafRefs);
    }
    EXPECT_LE(st.maxDepth, depthLimit);
    EXPECT_GE(st.sahCost, 0.0);
    EXPECT_GE(st.buildSeconds, 0.0);
    // A stats pass over the finished tree agrees with what the build reported.
    KdBuildStats again = computeKdStats(tree, p);
    EXPECT_EQ(again.nodes, st.nodes);
    EXPECT_EQ(again.leafRefs, st.leafRefs);
    EXPECT_DOUBLE_EQ(again.sahCost, st.sahCost);
}

KdTree buildAll(const Scene& s, const KdBuildParams& p = {})
{
    return buildKdTree(s, allPrims(s), toDouble(s.bounds()), p);
}

// --- clipTriangleBounds ---------------------------------------------------------------

const AabbD kUnit{dvec3(0), dvec3(1)};

TEST(ClipTriangleBounds, InsideReturnsExactBounds)
{
    AabbD r = clipTriangleBounds({0.1, 0.2, 0.3}, {0.9, 0.4, 0.5}, {0.5, 0.8, 0.6}, kUnit);
    EXPECT_EQ(r.lo, dvec3(0.1, 0.2, 0.3));
    EXPECT_EQ(r.hi, dvec3(0.9, 0.8, 0.6));
}

TEST(ClipTriangleBounds, OutsideIsEmpty)
{
    EXPECT_TRUE(clipTriangleBounds({2, 2, 2}, {3, 2, 2}, {2, 3, 2}, kUnit).empty());
    // Bounds overlap the box but the triangle passes by its corner.
    EXPECT_TRUE(clipTriangleBounds({1.5, 0.6, 0.5}, {0.6, 1.5, 0.5}, {3, 3, 0.5}, kUnit).empty());
    // Just beyond a face.
    EXPECT_TRUE(clipTriangleBounds({1.001, 0, 0}, {2, 0, 0}, {2, 1, 1}, kUnit).empty());
}

TEST(ClipTriangleBounds, Straddling)
{
    // x + y <= 2 in z = 0.25, cut to x in [0.5, 1.5], y in [-1, 1].
    AabbD box{{0.5, -1, -1}, {1.5, 1, 1}};
    AabbD r = clipTriangleBounds({0, 0, 0.25}, {2, 0, 0.25}, {0, 2, 0.25}, box);
    ASSERT_FALSE(r.empty());
    EXPECT_NEAR(r.lo.x, 0.5, 1e-9);
    EXPECT_NEAR(r.hi.x, 1.5, 1e-9);
    EXPECT_NEAR(r.lo.y, 0.0, 1e-9);
    EXPECT_NEAR(r.hi.y, 1.0, 1e-9);
    EXPECT_NEAR(r.lo.z, 0.25, 1e-9);
    EXPECT_NEAR(r.hi.z, 0.25, 1e-9);
    // Always inside the box.
    EXPECT_GE(r.lo.x, box.lo.x);
    EXPECT_LE(r.hi.x, box.hi.x);
}

TEST(ClipTriangleBounds, TouchingFaceEdgeCorner)
{
    // A vertex on the face x = 1 from outside.
    AabbD r = clipTriangleBounds({1, 0.5, 0.5}, {2, 0.5, 0.5}, {2, 0.6, 0.7}, kUnit);
    ASSERT_FALSE(r.empty());
    EXPECT_NEAR(r.lo.x, 1.0, 1e-9);
    EXPECT_NEAR(r.lo.y, 0.5, 1e-9);
    EXPECT_NEAR(r.hi.z, 0.5, 1e-9);
    // Lying in the face z = 1.
    r = clipTriangleBounds({0.2, 0.2, 1}, {3, 0.2, 1}, {0.2, 0.7, 1}, kUnit);
    ASSERT_FALSE(r.empty());
    EXPECT_NEAR(r.lo.z, 1.0, 1e-9); // widened by the tolerance, clamped to the box
    EXPECT_EQ(r.hi.z, 1.0);
    EXPECT_NEAR(r.hi.x, 1.0, 1e-12);
    // The half-plane y >= x touches the box [0.5,1]x[0,0.5] only at its corner (0.5,0.5).
    AabbD corner{{0.5, 0, -1}, {1, 0.5, 1}};
    r = clipTriangleBounds({0, 0, 0}, {1, 1, 0}, {0, 1, 0}, corner);
    ASSERT_FALSE(r.empty());
    EXPECT_NEAR(r.lo.x, 0.5, 1e-9);
    EXPECT_NEAR(r.hi.y, 0.5, 1e-9);
    // Edge touching an edge of the box.
    r = clipTriangleBounds({1, 1, 0.2}, {2, 2, 0.2}, {1, 3, 0.2}, kUnit);
    EXPECT_FALSE(r.empty());
}

TEST(ClipTriangleBounds, Degenerate)
{
    dvec3 p{0.3, 0.4, 0.5};
    AabbD r = clipTriangleBounds(p, p, p, kUnit);
    EXPECT_EQ(r.lo, p);
    EXPECT_EQ(r.hi, p);
    EXPECT_TRUE(clipTriangleBounds({2, 0, 0}, {2, 0, 0}, {2, 0, 0}, kUnit).empty());
    // Point on a corner.
    EXPECT_FALSE(clipTriangleBounds({1, 1, 1}, {1, 1, 1}, {1, 1, 1}, kUnit).empty());
    // Collinear "triangle": the segment (-1,0.5,0.5)-(2,0.5,0.5) with its midpoint.
    r = clipTriangleBounds({-1, 0.5, 0.5}, {2, 0.5, 0.5}, {0.5, 0.5, 0.5}, kUnit);
    ASSERT_FALSE(r.empty());
    EXPECT_NEAR(r.lo.x, 0.0, 1e-9);
    EXPECT_NEAR(r.hi.x, 1.0, 1e-9);
    EXPECT_NEAR(r.lo.y, 0.5, 1e-9);
    // A segment missing the box.
    EXPECT_TRUE(clipTriangleBounds({-1, 1.5, 0.5}, {2, 1.5, 0.5}, {0, 1.5, 0.5}, kUnit).empty());
    // Diagonal segment through the box.
    r = clipTriangleBounds({-1, -1, -1}, {2, 2, 2}, {0.5, 0.5, 0.5}, kUnit);
    ASSERT_FALSE(r.empty());
    EXPECT_NEAR(r.lo.z, 0.0, 1e-9);
    EXPECT_NEAR(r.hi.z, 1.0, 1e-9);
    // Empty box.
    EXPECT_TRUE(clipTriangleBounds(p, p, p, AabbD{}).empty());
}

TEST(ClipTriangleBounds, ConservativeOnRandomSamples)
{
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-2, 2), w(0, 1);
    int nonEmpty = 0;
    for (int iter = 0; iter < 3000; ++iter) {
        dvec3 a{u(rng), u(rng), u(rng)}, b{u(rng), u(rng), u(rng)}, c{u(rng), u(rng), u(rng)};
        dvec3 p{u(rng), u(rng), u(rng)}, q{u(rng), u(rng), u(rng)};
        AabbD box{glm::min(p, q), glm::max(p, q)};
        AabbD r = clipTriangleBounds(a, b, c, box);
        if (!r.empty()) {
            ++nonEmpty;
            EXPECT_TRUE(glm::all(glm::greaterThanEqual(r.lo, box.lo)));
            EXPECT_TRUE(glm::all(glm::lessThanEqual(r.hi, box.hi)));
        }
        for (int k = 0; k < 200; ++k) {
            double s = w(rng), t = w(rng);
            if (s + t > 1) s = 1 - s, t = 1 - t;
            dvec3 x = a + s * (b - a) + t * (c - a);
            bool inBox = glm::all(glm::greaterThanEqual(x, box.lo)) && glm::all(glm::lessThanEqual(x, box.hi));
            if (!inBox) continue;
            ASSERT_FALSE(r.empty()) << "sample inside the box but the clip is empty";
            EXPECT_TRUE(glm::all(glm::greaterThanEqual(x, r.lo - 1e-12)) &&
                        glm::all(glm::lessThanEqual(x, r.hi + 1e-12)));
        }
    }
    EXPECT_GT(nonEmpty, 100);
}

// --- builder ------------------------------------------------------------------------

TEST(KdBuilder, EmptyPrimsGiveOneEmptyLeaf)
{
    Scene s = randomSoup(10, 1);
    KdBuildParams p;
    KdTree t = buildKdTree(s, {}, toDouble(s.bounds()), p);
    ASSERT_EQ(t.nodes.size(), 1u);
    EXPECT_TRUE(t.nodes[0].isLeaf());
    EXPECT_EQ(t.nodes[0].primCount(), 0u);
    EXPECT_TRUE(t.leafIndices.empty());
    EXPECT_EQ(t.stats.emptyLeaves, 1u);
    // An empty scene's (empty) bounds work as well.
    Scene none = makeScene({});
    KdTree t2 = buildKdTree(none, {}, toDouble(none.bounds()), p);
    ASSERT_EQ(t2.nodes.size(), 1u);
    EXPECT_EQ(t2.nodes[0].primCount(), 0u);
}

TEST(KdBuilder, OneTriangle)
{
    Scene s = makeScene({{0, 0, 0}, {1, 0, 0}, {0, 1, 0.5f}});
    KdBuildParams p;
    KdTree t = buildAll(s, p);
    checkTree(s, allPrims(s), toDouble(s.bounds()), t, p);
    ASSERT_EQ(t.nodes.size(), 1u);
    EXPECT_EQ(t.nodes[0].primCount(), 1u);
    EXPECT_EQ(t.nodes[0].primOrOffset(), 0u); // inline index
}

TEST(KdBuilder, RandomSoup)
{
    Scene s = randomSoup(2000, 42);
    KdBuildParams p;
    KdTree t = buildAll(s, p);
    checkTree(s, allPrims(s), toDouble(s.bounds()), t, p);
    EXPECT_GT(t.stats.interiorNodes, 100u);
    // The SAH tree must be much cheaper than one leaf of everything.
    EXPECT_LT(t.stats.sahCost, 0.1 * p.intersectCost * 2000.0);
}

TEST(KdBuilder, LargeSoupUsesBinningAndStaysCorrect)
{
    Scene s = randomSoup(6000, 5, 0.2f);
    KdBuildParams p;
    KdTree t = buildAll(s, p);
    checkTree(s, allPrims(s), toDouble(s.bounds()), t, p);
}

TEST(KdBuilder, Clustered)
{
    Scene s = clustered(3000, 9);
    KdBuildParams p;
    KdTree t = buildAll(s, p);
    checkTree(s, allPrims(s), toDouble(s.bounds()), t, p);
    EXPECT_GT(t.stats.emptyLeaves, 0u); // empty space between the clusters is cut away
}

TEST(KdBuilder, AxisAlignedQuadGrid)
{
    Scene s = quadGrid(12);
    KdBuildParams p;
    KdTree t = buildAll(s, p);
    checkTree(s, allPrims(s), toDouble(s.bounds()), t, p);
    EXPECT_GT(t.stats.interiorNodes, 50u);
    // The binned edges fall on lattice planes, so some splits hold triangles lying in them:
    // the case where a planar triangle must end up in (at least) one child.
    std::set<float> lattice;
    for (const vec3& v : s.positions) lattice.insert(v.x);
    size_t inPlane = 0;
    forEachKdNode(t, [&](uint32_t i, const AabbD&, int) {
        if (!t.nodes[i].isLeaf() && lattice.count(t.nodes[i].split())) ++inPlane;
    });
    std::printf("quad grid: %zu of %llu splits lie on lattice planes\n", inPlane,
                (unsigned long long)t.stats.interiorNodes);
    EXPECT_GT(inPlane, 0u);
}

TEST(KdBuilder, TenThousandDuplicates)
{
    Scene s = duplicates(10000);
    KdBuildParams p;
    auto t0 = std::chrono::steady_clock::now();
    KdTree t = buildAll(s, p);
    double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_LT(secs, 5.0);
    checkTree(s, allPrims(s), toDouble(s.bounds()), t, p);
    EXPECT_LT(t.stats.nodes, 200u);
    // Forcing small leaves cannot make progress on identical copies and must still stop.
    KdBuildParams forced;
    forced.maxLeafPrims = 4;
    KdTree f = buildAll(s, forced);
    checkTree(s, allPrims(s), toDouble(s.bounds()), f, forced);
    EXPECT_LT(f.stats.nodes, 200u);
}

TEST(KdBuilder, PlanarSceneWithFlatRootBox)
{
    Scene s = planar(2000, 3);
    AabbD root = toDouble(s.bounds());
    ASSERT_EQ(root.lo.z, root.hi.z);
    KdBuildParams p;
    KdTree t = buildAll(s, p);
    checkTree(s, allPrims(s), root, t, p);
    EXPECT_GT(t.stats.interiorNodes, 100u);
    forEachKdNode(t, [&](uint32_t i, const AabbD&, int) {
        if (!t.nodes[i].isLeaf()) {
            EXPECT_NE(t.nodes[i].axis(), 2);
        }
    });
}

TEST(KdBuilder, AllDegenerate)
{
    Scene s = degenerate(2000, 11);
    KdBuildParams p;
    KdTree t = buildAll(s, p);
    checkTree(s, allPrims(s), toDouble(s.bounds()), t, p);
    EXPECT_GT(t.stats.interiorNodes, 100u);
    // All points on one line: the root box has zero area, its length is the measure.
    std::vector<vec3> v;
    for (int i = 0; i < 500; ++i) {
        vec3 x{float(i) * 0.37f, 1.0f, 2.0f};
        v.insert(v.end(), {x, x, x});
    }
    Scene line = makeScene(v);
    KdTree tl = buildAll(line, p);
    checkTree(line, allPrims(line), toDouble(line.bounds()), tl, p);
    EXPECT_GT(tl.stats.interiorNodes, 10u);
}

TEST(KdBuilder, SubsetInsideSmallerRootBox)
{
    Scene s = randomSoup(3000, 21);
    std::vector<uint32_t> prims;
    for (uint32_t i = 0; i < s.triangles.size(); i += 2) prims.push_back(i);
    AabbD root{dvec3(2.0), dvec3(7.0, 6.5, 7.25)};
    KdBuildParams p;
    KdTree t = buildKdTree(s, prims, root, p);
    checkTree(s, prims, root, t, p);
    // Nothing outside the root box is kept.
    std::vector<uint8_t> listed(s.triangles.size(), 0);
    forEachKdNode(t, [&](uint32_t i, const AabbD&, int) {
        if (t.nodes[i].isLeaf())
            for (uint32_t x : kdLeafPrims(t, t.nodes[i])) listed[x] = 1;
    });
    for (uint32_t x : prims) {
        dvec3 v[3];
        triVerts(s, x, v);
        if (clipTriangleBounds(v[0], v[1], v[2], grow(root, 1e-6)).empty()) {
            EXPECT_FALSE(listed[x]);
        }
    }
}

TEST(KdBuilder, DepthLimits)
{
    Scene s = randomSoup(2000, 8);
    KdBuildParams shallow;
    shallow.maxDepth = 3;
    KdTree t = buildAll(s, shallow);
    checkTree(s, allPrims(s), toDouble(s.bounds()), t, shallow);
    EXPECT_LE(t.stats.maxDepth, 3);

    KdBuildParams deep;
    deep.maxDepth = 1000;
    EXPECT_EQ(kdEffectiveMaxDepth(deep, 10), kMaxKdDepth);
    KdBuildParams autoDepth;
    EXPECT_EQ(kdEffectiveMaxDepth(autoDepth, 1024), 21); // round(8 + 1.3 * 10)
    EXPECT_EQ(kdEffectiveMaxDepth(autoDepth, size_t(1) << 50), kMaxKdDepth);

    // Forced splits with cheap traversal go deep, but never past the limit.
    KdBuildParams forced;
    forced.maxDepth = 1000;
    forced.maxLeafPrims = 1;
    forced.traversalCost = 1.0;
    KdTree f = buildAll(clustered(1500, 4), forced);
    EXPECT_LE(f.stats.maxDepth, kMaxKdDepth);
}

TEST(KdBuilder, MaxLeafPrimsForcesSplits)
{
    Scene s = randomSoup(2000, 13);
    KdBuildParams lazy;
    lazy.traversalCost = 500; // the SAH alone would keep big leaves
    KdTree a = buildAll(s, lazy);
    KdBuildParams forced = lazy;
    forced.maxLeafPrims = 8;
    KdTree b = buildAll(s, forced);
    checkTree(s, allPrims(s), toDouble(s.bounds()), b, forced);
    EXPECT_GT(b.stats.leaves, a.stats.leaves);
    uint64_t big = 0;
    for (size_t i = 9; i < b.stats.leafHistogram.size(); ++i) big += b.stats.leafHistogram[i];
    EXPECT_LT(double(big), 0.2 * double(b.stats.leaves));
}

TEST(KdBuilder, Deterministic)
{
    Scene s = randomSoup(4000, 99);
    KdBuildParams p;
    KdTree a = buildAll(s, p);
    KdTree b = buildAll(s, p);
    ASSERT_EQ(a.nodes.size(), b.nodes.size());
    for (size_t i = 0; i < a.nodes.size(); ++i) {
        ASSERT_EQ(a.nodes[i].word0, b.nodes[i].word0) << i;
        ASSERT_EQ(a.nodes[i].word1, b.nodes[i].word1) << i;
    }
    EXPECT_EQ(a.leafIndices, b.leafIndices);
    // The leaf contents do not depend on the order of the prims list either.
    std::vector<uint32_t> rev = allPrims(s);
    std::reverse(rev.begin(), rev.end());
    KdTree c = buildKdTree(s, rev, toDouble(s.bounds()), p);
    ASSERT_EQ(a.nodes.size(), c.nodes.size());
    for (size_t i = 0; i < a.nodes.size(); ++i) {
        ASSERT_EQ(a.nodes[i].word0, c.nodes[i].word0) << i;
        ASSERT_EQ(a.nodes[i].word1, c.nodes[i].word1) << i;
    }
    EXPECT_EQ(a.leafIndices, c.leafIndices);
}

TEST(KdBuilder, ThreadCountDoesNotChangeTheTree)
{
    // Large enough that subtrees are built as parallel tasks and spliced.
    Scene s = randomSoup(40000, 77, 0.15f, 0);
    KdBuildParams one;
    one.threads = 1;
    KdBuildParams four;
    four.threads = 4;
    KdTree a = buildAll(s, one);
    KdTree b = buildAll(s, four);
    ASSERT_EQ(a.nodes.size(), b.nodes.size());
    for (size_t i = 0; i < a.nodes.size(); ++i) {
        ASSERT_EQ(a.nodes[i].word0, b.nodes[i].word0) << i;
        ASSERT_EQ(a.nodes[i].word1, b.nodes[i].word1) << i;
    }
    EXPECT_EQ(a.leafIndices, b.leafIndices);
    checkTree(s, allPrims(s), toDouble(s.bounds()), b, four);
}

TEST(KdBuilder, InvalidPrimsAreRejected)
{
    Scene s = randomSoup(10, 1);
    KdBuildParams p;
    EXPECT_THROW(buildKdTree(s, {0, 1, 99}, toDouble(s.bounds()), p), std::logic_error);
    EXPECT_THROW(buildKdTree(s, {0, 1, 1}, toDouble(s.bounds()), p), std::logic_error);
    Scene big = randomSoup(100, 2);
    EXPECT_THROW(buildKdTree(big, {5, 3, 5}, toDouble(big.bounds()), p), std::logic_error); // sorted check
    AabbD nanBox{dvec3(0), dvec3(std::nan(""))};
    EXPECT_THROW(buildKdTree(s, {0}, nanBox, p), std::logic_error);
}

// Speed check, not run by default:
//   unit_kd_builder --gtest_also_run_disabled_tests --gtest_filter='*Speed*'
// GRUG_KD_SPEED_TRIS overrides the triangle count (default 1M).
TEST(KdBuilder, DISABLED_Speed)
{
    size_t n = 1000000;
    if (const char* e = std::getenv("GRUG_KD_SPEED_TRIS")) n = size_t(std::atoll(e));
    // Triangles of about the mean spacing, like a tessellated scene; or GRUG_KD_SPEED_SCENE=grid
    // for axis-aligned walls (about n triangles).
    float size = 10.0f / std::cbrt(float(n)); // GRUG_KD_SPEED_SIZE scales it
    if (const char* e = std::getenv("GRUG_KD_SPEED_SIZE")) size *= float(std::atof(e));
    const char* kind = std::getenv("GRUG_KD_SPEED_SCENE");
    Scene s =
        kind && std::string(kind) == "grid" ? quadGrid(int(std::cbrt(double(n) / 5.0))) : randomSoup(n, 1234, size, 0);
    n = s.triangles.size();
    KdBuildParams p;
    if (const char* e = std::getenv("GRUG_KD_THREADS")) p.threads = std::atoi(e);
    KdTree t = buildAll(s, p);
    const KdBuildStats& st = t.stats;
    std::printf("kd build: %zu tris in %.3f s: %llu nodes, %llu leaves (%llu empty), %llu refs "
                "(%.2f/tri), max depth %d, avg leaf depth %.2f, SAH %.2f\n",
                n, st.buildSeconds, (unsigned long long)st.nodes, (unsigned long long)st.leaves,
                (unsigned long long)st.emptyLeaves, (unsigned long long)st.leafRefs, double(st.leafRefs) / double(n),
                st.maxDepth, st.avgLeafDepth, st.sahCost);
    EXPECT_LT(st.buildSeconds, 10.0);
}

} // namespace
} // namespace grug
