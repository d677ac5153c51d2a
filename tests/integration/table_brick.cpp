// The compact tables (build.grug.table = "brick", "brick_kd") in the timed platform: AT and LT give
// the hits of the functional mode, which are the direct table's bit for bit; the
// timed reads are functional's, the second-level reads (table_cells) included; the
// table memory serves both levels (its accesses are every table read), on chip and
// DRAM-resident behind a table cache. Pow2 and bounds grids. One machine per TEST
// (SystemC), so run them through ctest.
#include <cstring>

#include <gtest/gtest.h>

#include "RayGenerators.h"
#include "TimedRun.h"
#include "image/ImageBuilder.h"
#include "procedural/Procedural.h"
#include "rays/RayGen.h"

using namespace grug;

namespace {

ImageBuildParams params(GridFit fit, TableEncoding e, int brickLog2 = 2)
{
    ImageBuildParams p;
    p.buildKd = false;
    p.grug.log2Cells = 5;
    p.grug.gridFit = fit;
    p.grug.table = e;
    p.grug.tableBrickLog2 = brickLog2;
    return p;
}

void check(TimedMode mode, GridFit fit, bool tableInDram, TableEncoding enc = TableEncoding::Brick)
{
    const Scene scene = makeProcedural("proc:room:3000:4");
    const MemoryImage direct = buildImage(scene, params(fit, TableEncoding::Direct));
    // brick_kd at 8-cell bricks: inline trees and blocks both
    const MemoryImage brick = buildImage(scene, params(fit, enc, enc == TableEncoding::BrickKd ? 3 : 2));
    std::vector<Ray> rays = primaryRays(chooseCamera(scene, "", 1.0f), 20, 20);
    const auto extra = test::randomRays(scene, 300, 7);
    rays.insert(rays.end(), extra.begin(), extra.end());

    TimedSpec s;
    s.mode = mode;
    s.cores = 3;
    s.timing.raysInFlight = 4;
    s.quantumPs = 50000;
    s.dram.channels = 2;
    if (tableInDram) {
        s.table.inDram = true;
        s.tableCache.enabled = true;
        s.tableCache.geometry = CacheGeometry::fromCapacity(2 * 1024, 64, 4, 4, 2 * s.timing.corePeriodPs);
    }
    const auto timed = runTimed(brick, {Scheme::Grug}, rays, Query::Closest, s);
    ASSERT_EQ(timed.size(), 1u);
    const auto& t = timed[0];

    std::vector<Hit> hd, hb;
    const SchemeStats d = runFunctional(direct, Scheme::Grug, rays, Query::Closest, &hd);
    const SchemeStats f = runFunctional(brick, Scheme::Grug, rays, Query::Closest, &hb);
    size_t differFromDirect = 0, differTimed = 0;
    for (size_t i = 0; i < rays.size(); ++i) {
        differFromDirect += std::memcmp(&hd[i], &hb[i], sizeof(Hit)) != 0;
        differTimed += !sameHit(hb[i], t.hits[i]);
    }
    EXPECT_EQ(differFromDirect, 0u) << "functional brick hits are direct's bit for bit";
    EXPECT_EQ(differTimed, 0u) << "timed hits equal functional hits";
    for (int r = 0; r < kRegionCount; ++r) {
        EXPECT_EQ(t.functional.reads[size_t(r)], f.reads[size_t(r)]) << regionName(Region(r));
        if (!isTableRegion(Region(r))) {
            EXPECT_EQ(f.reads[size_t(r)], d.reads[size_t(r)]) << regionName(Region(r));
        }
    }
    const uint64_t level2 = f.reads[size_t(Region::TableCells)];
    ASSERT_GT(level2, 0u) << "some lookups land in non-uniform bricks";
    EXPECT_EQ(f.reads[size_t(Region::TableBricks)], d.reads[size_t(Region::HashTable)]);
    EXPECT_EQ(grug::stats::toJson(t.report)["table_memory"]["accesses"].get<uint64_t>(),
              f.reads[size_t(Region::TableBricks)] + level2)
        << "the table memory serves both levels";
    if (tableInDram) {
        const auto tc = grug::stats::toJson(t.report)["caches"]["table_cache"]["by_region"];
        ASSERT_TRUE(tc.contains("table_cells")) << tc.dump();
        EXPECT_EQ(tc["table_cells"]["accesses"].get<uint64_t>(), level2);
        EXPECT_EQ(tc["table_bricks"]["accesses"].get<uint64_t>(), f.reads[size_t(Region::TableBricks)]);
        EXPECT_FALSE(tc.contains("hash_table"));
    }
}

} // namespace

TEST(TableBrick, AtMatchesFunctionalAndDirectPow2)
{
    check(TimedMode::At, GridFit::Pow2, false);
}
TEST(TableBrick, LtMatchesFunctionalAndDirectPow2)
{
    check(TimedMode::Lt, GridFit::Pow2, false);
}
TEST(TableBrick, AtMatchesFunctionalAndDirectBounds)
{
    check(TimedMode::At, GridFit::Bounds, false);
}
TEST(TableBrick, LtMatchesFunctionalAndDirectBounds)
{
    check(TimedMode::Lt, GridFit::Bounds, false);
}
TEST(TableBrick, AtTableInDramBehindATableCache)
{
    check(TimedMode::At, GridFit::Bounds, true);
}
TEST(TableBrick, LtTableInDramBehindATableCache)
{
    check(TimedMode::Lt, GridFit::Bounds, true);
}
TEST(TableBrick, AtBrickKd)
{
    check(TimedMode::At, GridFit::Bounds, false, TableEncoding::BrickKd);
}
TEST(TableBrick, LtBrickKdTableInDram)
{
    check(TimedMode::Lt, GridFit::Pow2, true, TableEncoding::BrickKd);
}
