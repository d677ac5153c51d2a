// Hard cases at the edges of the integer space: the scene's max face (case 1), origins
// one ulp either side of a cell or group boundary (case 2), origins exactly on a group
// boundary moving down the axis (case 3), and triangles within one ulp of a cell
// boundary (case 20). Every ray is checked against brute force for both schemes.
#include <array>

#include "HardCases.h"
#include "accel/Clip.h"

using namespace grug;
using namespace grug::hard;

namespace {

const AabbD kUnitBox{glm::dvec3(0), glm::dvec3(1)};

// Starts the ray on a GrUG kernel and checks the start point and the first table read:
// every unit within [0, 2^N - 1], the expected start units where given, and a hash
// address inside the table. Returns false when the ray needs no memory at all.
bool checkStart(Driver& drv, const MemoryImage& img, const Ray& r, const std::string& what, const int64_t* expectUnits)
{
    const GridSpace g = img.constants.grid();
    Kernel& k = drv.kernel();
    k.start(r, Query::Closest);
    if (k.done()) return false;
    const uint32_t* q = static_cast<GrugTraversal&>(k).startUnits();
    for (int a = 0; a < 3; ++a) {
        EXPECT_LE(uint64_t(q[a]), g.maxUnit(a)) << what << " axis " << a;
        if (expectUnits && expectUnits[a] >= 0) {
            EXPECT_EQ(int64_t(q[a]), expectUnits[a]) << what << " axis " << a << " " << describeRay(r);
        }
    }
    const MemRequest& rq = k.request();
    // The first table read: the cell's entry (direct) or its brick's (brick).
    const Region first = img.constants.tableEncoding ? Region::TableBricks : Region::HashTable;
    EXPECT_EQ(rq.region, first) << what;
    EXPECT_GE(rq.addr, img.base(first)) << what;
    EXPECT_LE(rq.addr + rq.bytes, img.base(first) + img.size(first))
        << what << ": out-of-range hash for " << describeRay(r);
    return true;
}

// Case 1 rays: origins on the max face, edge or corner (inward, along, outward and
// axis-aligned), and entries from outside onto the same points.
struct MaxFaceRays {
    std::vector<Ray> inside, entries;
    std::vector<std::array<int, 3>> entryMax; // axes whose entry point is exactly 1
    std::vector<Ray> all() const
    {
        std::vector<Ray> a = inside;
        a.insert(a.end(), entries.begin(), entries.end());
        return a;
    }
};

MaxFaceRays maxFaceRays()
{
    MaxFaceRays out;
    test::Rng rng(11);
    for (int n = 0; n < 300; ++n) {
        // Which axes sit on the max: one (face), two (edge) or three (corner).
        const int mask = 1 + int(rng.below(7));
        glm::vec3 o(rng.uniform(), rng.uniform(), rng.uniform());
        for (int a = 0; a < 3; ++a)
            if (mask >> a & 1) o[a] = 1.0f;
        glm::vec3 d = randomUnit(rng);
        switch (n % 4) {
        case 0: // inward on the max axes
            for (int a = 0; a < 3; ++a)
                if (mask >> a & 1) d[a] = -std::abs(d[a]) - 0.05f;
            break;
        case 1: // along the face
            for (int a = 0; a < 3; ++a)
                if (mask >> a & 1) d[a] = rng.below(2) ? 0.0f : -0.0f;
            if (d == glm::vec3(0)) d = {-1, 0, 0};
            break;
        case 2: // outward: leaves at once
            for (int a = 0; a < 3; ++a)
                if (mask >> a & 1) d[a] = std::abs(d[a]) + 0.05f;
            break;
        default: { // axis-aligned, inward
            const int a = int(rng.below(3));
            d = glm::vec3(0);
            d[a] = (mask >> a & 1) ? -1.0f : (rng.below(2) ? 1.0f : -1.0f);
        }
        }
        out.inside.push_back(makeRay(o, d));
        // From outside, onto the same point: o + 0.5 on the max axes, d = -0.5 there, so
        // the entry parameter is exactly 1 and the entry point exactly 1 on those axes.
        glm::vec3 eo = o, ed = 0.3f * randomUnit(rng);
        std::array<int, 3> ax{0, 0, 0};
        for (int a = 0; a < 3; ++a)
            if (mask >> a & 1) {
                eo[a] = 1.5f;
                ed[a] = -0.5f;
                ax[size_t(a)] = 1;
            } else {
                eo[a] = o[a] - ed[a];
            }
        out.entries.push_back(makeRay(eo, ed));
        out.entryMax.push_back(ax);
    }
    return out;
}

void checkMaxFace(const Scene& s, const Built& b, const MaxFaceRays& m)
{
    const GridSpace g = b.img.constants.grid();
    Driver drv(b.img, Scheme::Grug);
    for (const Ray& r : m.inside) {
        int64_t want[3];
        for (int a = 0; a < 3; ++a) want[a] = g.quantize(a, double(r.o[a]));
        EXPECT_TRUE(checkStart(drv, b.img, r, "case 1 inside, " + b.grid.name(), want));
    }
    for (size_t i = 0; i < m.entries.size(); ++i) {
        int64_t want[3];
        for (int a = 0; a < 3; ++a) want[a] = m.entryMax[i][size_t(a)] ? int64_t(g.maxUnit(a)) : -1;
        // The ray may miss the box where its other axes leave [0,1]; then nothing is read.
        checkStart(drv, b.img, m.entries[i], "case 1 entry, " + b.grid.name(), want);
    }
    expectMatchesBruteForce("1 max face", s, b, m.all());
}

// Case 2 on one image; returns the rays used.
std::vector<Ray> checkUlpBoundary(const Scene& s, const Built& b)
{
    const GridSpace g = b.img.constants.grid();
    test::Rng rng(100 + uint64_t(g.log2Cells) * 7 + uint64_t(g.bits));
    std::vector<Ray> rays;
    for (int a = 0; a < 3; ++a) {
        std::vector<float> planes = gridPlanes(g, a);
        const std::vector<float> gp = groupPlanes(b.img, a);
        // On fine grids keep a sample of the cell planes; most group planes are kept.
        if (planes.size() > 24) {
            std::vector<float> keep;
            for (size_t i = 0; i < planes.size(); i += planes.size() / 24) keep.push_back(planes[i]);
            planes = keep;
        }
        for (size_t i = 0; i < gp.size(); i += 1 + gp.size() / 48) planes.push_back(gp[i]);
        for (float p : planes) {
            const uint32_t c = g.cellOfUnits(g.quantize(a, double(p)));
            EXPECT_EQ(double(p), g.cellPlane(a, c)) << "a plane starts its cell";
            EXPECT_EQ(g.cellOfUnits(g.quantize(a, double(down(p)))), c - 1) << "one ulp below: the cell below";
            EXPECT_EQ(g.cellOfUnits(g.quantize(a, double(up(p)))), c) << "one ulp above: the same cell";
            for (float x : {down(p), p, up(p)}) {
                glm::vec3 o(rng.uniform(), rng.uniform(), rng.uniform());
                o[a] = x;
                glm::vec3 across(0), along = randomUnit(rng);
                across[a] = rng.below(2) ? 1.0f : -1.0f;
                along[a] = 0.0f;
                rays.push_back(makeRay(o, across));
                rays.push_back(makeRay(o, -across));
                rays.push_back(makeRay(o, randomUnit(rng)));
                if (along != glm::vec3(0)) rays.push_back(makeRay(o, along));
                // Aimed at a vertex, so that hits near the plane are likely.
                const glm::vec3 v = s.positions[rng.below(uint32_t(s.positions.size()))];
                if (v != o) rays.push_back(makeRay(o, v - o));
            }
        }
    }
    expectMatchesBruteForce("2 ulp boundary", s, b, rays);
    return rays;
}

// Case 3 on one image; returns the rays used.
std::vector<Ray> checkOnGroupBoundary(const Scene& s, const Built& b)
{
    const GridSpace g = b.img.constants.grid();
    Driver drv(b.img, Scheme::Grug);
    test::Rng rng(300 + uint64_t(g.log2Cells) * 5 + uint64_t(g.bits));
    std::vector<Ray> rays;
    size_t checked = 0;
    for (int a = 0; a < 3; ++a) {
        const std::vector<float> gp = groupPlanes(b.img, a);
        for (size_t i = 0; i < gp.size(); i += 1 + gp.size() / 64) {
            for (int v = 0; v < 3; ++v) {
                glm::vec3 o(rng.range(0.02f, 0.98f), rng.range(0.02f, 0.98f), rng.range(0.02f, 0.98f));
                o[a] = gp[i];
                glm::vec3 d(0);
                if (v == 0)
                    d[a] = -1.0f;
                else
                    d = randomUnit(rng);
                d[a] = -std::max(std::abs(d[a]), 0.3f);
                if (v == 2) { // aimed below the plane at a vertex, when one is there
                    const glm::vec3 t = s.positions[rng.below(uint32_t(s.positions.size()))];
                    if (t[a] < gp[i]) d = t - o;
                }
                const Ray r = makeRay(o, d);
                rays.push_back(r);
                // Expected first cell: the floor of the origin, one lower on every axis
                // where it sits exactly on a plane and the (quantised) direction is negative.
                uint32_t cell[3];
                int64_t dq[3];
                const float df[3] = {d.x, d.y, d.z};
                quantiseDirection(g, df, dq);
                for (int k = 0; k < 3; ++k) {
                    const uint32_t q = g.quantize(k, double(o[k]));
                    cell[k] = g.cellOfUnits(q);
                    if (dq[k] < 0 && cell[k] > 0 && q % g.unitsPerCell() == 0) --cell[k];
                }
                EXPECT_LT(cell[a], g.cellOfUnits(g.quantize(a, double(o[a])))) << "starts below the plane";
                const RayRun run = drv.run(r, Query::Closest);
                if (run.records.empty()) {
                    ADD_FAILURE() << "case 3, " << b.grid.name() << ": no group read for " << describeRay(r);
                    continue;
                }
                EXPECT_EQ(run.records[0], tableEntry(b.img, cell))
                    << "case 3, " << b.grid.name() << ": first group for " << describeRay(r);
                ++checked;
            }
        }
    }
    if (b.grid.threshold != Threshold::Sah) {
        EXPECT_GT(checked, 0u) << b.grid.name() << " has group boundaries";
    }
    // On the z = 0.5 floor, moving down: the floor is hit at t = 0 (closed interval).
    const Ray onFloor = makeRay({0.4f, 0.6f, 0.5f}, {0.1f, 0.0f, -1.0f});
    EXPECT_GE(bruteForce(s, onFloor).prim, 0);
    EXPECT_EQ(bruteForce(s, onFloor).t, 0.0f);
    rays.push_back(onFloor);
    expectMatchesBruteForce("3 on group boundary", s, b, rays);
    return rays;
}

// Every grid case of the standard sweep with an interior plane.
std::vector<GridCase> planeGrids()
{
    std::vector<GridCase> out;
    for (const GridCase& g : standardGrids())
        if (g.log2Cells > 0) out.push_back(g);
    return out;
}

} // namespace

// Case 1 (GridSpace): x == max quantises to 2^N - 1, in the last cell; beyond max, +inf
// and huge values clamp there; below min, -inf and NaN give 0. No value leaves the grid.
TEST(MaxFace, QuantizeClampsTheMaxFaceIntoTheLastCell)
{
    for (int k : {0, 3, 6, 9})
        for (int bits : {16, 24, 32}) {
            const GridSpace g = GridSpace::fit(Aabb{glm::vec3(0), glm::vec3(1)}, k, bits);
            const AabbD wb = g.worldBox();
            ASSERT_EQ(wb.lo, kUnitBox.lo) << "the unit cube is its own grid";
            ASSERT_EQ(wb.hi, kUnitBox.hi);
            const uint32_t last = g.maxCellsPerAxis() - 1;
            for (int a = 0; a < 3; ++a) {
                EXPECT_EQ(g.quantize(a, 1.0), g.maxUnit()) << "k=" << k << " N=" << bits;
                EXPECT_EQ(g.cellOfUnits(g.quantize(a, 1.0)), last);
                EXPECT_EQ(g.cellOfUnits(g.quantize(a, double(down(1.0f)))), last);
                for (double x : {double(up(1.0f)), 2.0, 1e30, double(kInf)}) EXPECT_EQ(g.quantize(a, x), g.maxUnit());
                for (double x : {0.0, -0.0, double(down(0.0f)), -1e30, -double(kInf), double(kNaN)})
                    EXPECT_EQ(g.quantize(a, x), 0u) << x;
                EXPECT_LT(g.hash(last, last, last), g.cellCount());
            }
        }
}

// Case 1 (traversal): origins on the max face, edge and corner, and entries onto them
// from outside. Expected: the start units are within range and equal the exact floor
// (2^N - 1 on the max axes), the hash is inside the table, and hits equal brute force.
TEST(MaxFace, OriginsAndEntriesOnTheMaxFaceEdgeAndCorner)
{
    const Scene s = hardScene();
    const MaxFaceRays m = maxFaceRays();
    for (const GridCase& gc : standardGrids()) checkMaxFace(s, *buildGrugImage(s, gc), m);
    expectMatchesBruteForce("1 max face", s, *buildKdImage(s), m.all());
}

// Case 1 at 2^0 cells and N = 32, the widest legal fixed point on the smallest grid
// (cellShift() == 32). Expected: every unit is in cell 0, the hash is entry 0, and
// rays match brute force (no read outside the one-entry table).
TEST(MaxFace, SingleCellGridAt32Bits)
{
    const Scene s = hardScene();
    const GridSpace g = GridSpace::fit(s.bounds(), 0, 32);
    for (uint32_t q : {0u, 5u, 1u << 31, uint32_t(g.maxUnit())})
        EXPECT_EQ(g.cellOfUnits(q), 0u) << "unit " << q << " of a single-cell grid (shift " << g.cellShift() << ")";
    const auto b = buildGrugImage(s, {0, 32, Threshold::Cells, 1});
    checkMaxFace(s, *b, maxFaceRays());
    expectMatchesBruteForce("1 single cell N=32", s, *b, test::randomRays(s, 200, 3));
}

// Case 2: origins one ulp below, on and one ulp above cell planes and group boundary
// planes, with directions across, along and away from the plane. Expected: the floor
// puts down(p) in the cell below and p, up(p) in the cell above; hits equal brute force.
TEST(Boundaries, OriginOneUlpEitherSideOfACellOrGroupBoundary)
{
    const Scene s = hardScene();
    std::vector<Ray> kdRays;
    for (const GridCase& gc : planeGrids()) {
        const auto rays = checkUlpBoundary(s, *buildGrugImage(s, gc));
        kdRays.insert(kdRays.end(), rays.begin(), rays.begin() + std::min<size_t>(rays.size(), 600));
    }
    expectMatchesBruteForce("2 ulp boundary", s, *buildKdImage(s), kdRays);
}

// Case 3: origin exactly on a group boundary, moving down that axis. Expected: the
// traversal starts in the group below (the zero-length piece above is not visited
// first), and hits, including the z = 0.5 floor hit at t = 0, equal brute force.
TEST(Boundaries, OriginOnAGroupBoundaryMovingDownStartsInTheLowerGroup)
{
    const Scene s = hardScene();
    std::vector<Ray> kdRays;
    for (const GridCase& gc : planeGrids()) {
        const auto rays = checkOnGroupBoundary(s, *buildGrugImage(s, gc));
        kdRays.insert(kdRays.end(), rays.begin(), rays.begin() + std::min<size_t>(rays.size(), 400));
    }
    expectMatchesBruteForce("3 on group boundary", s, *buildKdImage(s), kdRays);
}

// Cases 1, 2 and 3 on one 512^3 grid (built once: its table is 512 MiB).
TEST(Boundaries, MaxFaceUlpAndGroupBoundariesAt512)
{
    const Scene s = hardScene();
    const auto b = buildGrugImage(s, {9, 24, Threshold::Prims, 1});
    checkMaxFace(s, *b, maxFaceRays());
    checkUlpBoundary(s, *b);
    checkOnGroupBoundary(s, *b);
}

// Case 20: slivers reaching one ulp across the planes x = 0.5, y = 0.25 and z = 0.375
// (cell planes of every grid from 2^3). Expected: each is listed in every group whose
// closed box it touches, and in every group whose margin-grown box it touches (checked
// in the built forest: records + subtree leaves); rays at the sliver tips match brute force.
TEST(Boundaries, TriangleWithinOneUlpOfACellBoundaryIsInEveryGroupItTouches)
{
    Scene s = test::emptyScene("slivers");
    test::addTriangle(s, {0, 0, 0}, {0.05f, 0, 0}, {0, 0.05f, 0}); // bounds: min corner
    test::addTriangle(s, {1, 1, 1}, {0.95f, 1, 1}, {1, 0.95f, 1}); // bounds: max corner
    std::vector<glm::vec3> tips;
    const std::pair<int, float> planes[] = {{0, 0.5f}, {1, 0.25f}, {2, 0.375f}};
    for (const auto& [a, p] : planes) {
        const int b = (a + 1) % 3, c = (a + 2) % 3;
        for (int side : {-1, 1}) {
            auto at = [&](float along, float u, float v) {
                glm::vec3 x;
                x[a] = along;
                x[b] = u;
                x[c] = v;
                return x;
            };
            const float tip = side > 0 ? up(p) : down(p), base = p - float(side) * 0.1f;
            // Pokes one ulp across the plane; touches it exactly; lies one ulp beside it.
            test::addTriangle(s, at(tip, 0.6f, 0.6f), at(base, 0.65f, 0.6f), at(base, 0.6f, 0.65f));
            test::addTriangle(s, at(p, 0.3f, 0.7f), at(base, 0.35f, 0.7f), at(base, 0.3f, 0.75f));
            test::addTriangle(s, at(tip, 0.2f, 0.2f), at(tip, 0.3f, 0.2f), at(tip, 0.2f, 0.3f));
            tips.push_back(at(tip, 0.6f, 0.6f));
            tips.push_back(at(p, 0.3f, 0.7f));
            tips.push_back(at(tip, 0.25f, 0.22f));
        }
    }
    std::vector<GridCase> grids = {{3, 16, Threshold::Cells, 1}, {3, 32, Threshold::Cells, 1},
                                   {6, 24, Threshold::Cells, 1}, {6, 32, Threshold::Prims, 1},
                                   {6, 16, Threshold::Sah, 8},   {9, 32, Threshold::Cells, 1}};
    for (const GridCase& gc : grids) {
        const auto b = buildGrugImage(s, gc);
        const GridSpace g = b->img.constants.grid();
        const std::vector<GroupRecord> recs = groupRecords(b->img);
        size_t touching = 0;
        for (const GroupRecord& rec : recs) {
            const uint32_t lo[3] = {rec.lo[0], rec.lo[1], rec.lo[2]}, hi[3] = {rec.hi[0], rec.hi[1], rec.hi[2]};
            const std::set<uint32_t> listed = groupTriangles(b->img, rec);
            const AabbD closed = g.cellBox(lo, hi, 0), grown = g.cellBox(lo, hi, int64_t(b->img.constants.marginUnits));
            for (uint32_t t = 2; t < s.triangles.size(); ++t) {
                const auto& tri = s.triangles[t];
                const glm::dvec3 v0(s.positions[tri[0]]), v1(s.positions[tri[1]]), v2(s.positions[tri[2]]);
                if (!clipTriangleBounds(v0, v1, v2, closed).empty()) {
                    ++touching;
                    EXPECT_TRUE(listed.count(t)) << "case 20, " << gc.name() << ": sliver " << t
                                                 << " touches the closed box of a group that does not list it";
                }
                if (!clipTriangleBounds(v0, v1, v2, grown).empty()) {
                    EXPECT_TRUE(listed.count(t)) << "case 20, " << gc.name() << ": sliver " << t
                                                 << " touches a group's margin box but is not listed";
                }
            }
        }
        EXPECT_GT(touching, 0u);
    }
    test::Rng rng(20);
    std::vector<Ray> rays;
    for (const glm::vec3& t : tips)
        for (int k = 0; k < 12; ++k) {
            glm::vec3 o(rng.range(-0.2f, 1.2f), rng.range(-0.2f, 1.2f), rng.range(-0.2f, 1.2f));
            if (k < 6) {
                const int a = k % 3;
                o = t;
                o[a] = k < 3 ? -0.5f : 1.5f;
            }
            rays.push_back(makeRay(o, t - o));
        }
    expectAllMatch("20 sliver near boundary", s, rays, grids);
}
