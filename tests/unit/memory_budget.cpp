// run.max_memory_mb: the bound (explicit or auto), the estimate of a run's memory
// (frame, rays a timed run holds, GrUG table), and the error naming what to change.
#include <gtest/gtest.h>

#include "Config.h"
#include "FunctionalStream.h"
#include "MemoryBudget.h"
#include "Params.h"
#include "geometry/Error.h"

using namespace grug;

namespace {

Params params(const std::vector<std::string>& sets)
{
    Config c;
    for (const std::string& s : sets) c.setAssignment(s);
    Params p = Params::fromConfig(c);
    c.checkAllRead();
    return p;
}

std::string failure(const Params& p, const RunShape& s, const MemoryBound& b)
{
    try {
        checkRunMemory(p, s, b);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

void expectNames(const std::string& msg, const std::vector<std::string>& words)
{
    ASSERT_FALSE(msg.empty()) << "expected an error";
    for (const std::string& w : words) EXPECT_NE(msg.find(w), std::string::npos) << w << " in: " << msg;
}

} // namespace

TEST(MemoryBudget, BoundIsTheKeyOrThreeQuartersOfPhysicalMemory)
{
    EXPECT_EQ(memoryBound(512, 8000000000ull).bytes, 512000000ull);
    EXPECT_EQ(memoryBound(512, 8000000000ull).why, "run.max_memory_mb = 512");
    const MemoryBound autoBound = memoryBound(0, 8000000000ull);
    EXPECT_EQ(autoBound.bytes, 6000000000ull);
    EXPECT_NE(autoBound.why.find("auto"), std::string::npos) << autoBound.why;
    EXPECT_EQ(memoryBound(0, 0).bytes, UINT64_MAX) << "unknown memory: no bound rather than a wrong one";
    EXPECT_GT(physicalMemoryBytes(), uint64_t(64) << 20) << "this machine's memory is readable";
    EXPECT_EQ(params({}).run.maxMemoryMb, 0) << "the default is auto";
    EXPECT_THROW(params({"run.max_memory_mb=-1"}), InputError);
}

TEST(MemoryBudget, EstimateCountsFramePixelsTimedRaysAndTheTable)
{
    RunShape s;
    s.schemes = 2;
    s.pixels = 1000;
    const MemoryEstimate f = estimateRunMemory(s, 1000000);
    EXPECT_EQ(f.bytesPerPixel, 12u + 4 + 4 + 12 + 2 * 4 + 7u) << "colour, depth, id, normal, a reads layer each, PNG";
    EXPECT_EQ(f.frameBytes, 1000 * f.bytesPerPixel);
    EXPECT_EQ(f.rayBytes, 0u) << "a functional run streams its rays";
    EXPECT_EQ(f.bufferBytes, kStreamChunkRays * kStreamBytesPerJob * 2);
    EXPECT_EQ(f.tableBytes, 0u) << "no GrUG, no table";
    s.timed = true;
    s.grug = true;
    const MemoryEstimate t = estimateRunMemory(s, 1000000);
    EXPECT_EQ(t.bytesPerPixel, f.bytesPerPixel + 2 * 4) << "a cycles layer per scheme";
    EXPECT_GT(t.bytesPerRay, 2 * (sizeof(RayJob) + kTimedResultBytes)) << "each machine holds a job and a result";
    EXPECT_EQ(t.rayBytes, 1000 * t.bytesPerRay);
    EXPECT_EQ(t.tableBytes, 1000000u);
    s.cameraRays = false;
    s.pixels = 0;
    s.fileRays = 10000000;
    EXPECT_EQ(estimateRunMemory(s, 0).rayBytes, 10000000 * t.bytesPerRay);
    s.timed = false;
    EXPECT_EQ(estimateRunMemory(s, 0).rayBytes, 0u) << "ten million streamed rays cost nothing per ray";
}

// The table of each encoding: direct 4 B a cell (a bounds grid's real counts), brick
// 4 B a brick (partial bricks at the max faces count) plus the build's slabs.
TEST(MemoryBudget, TableEstimateFollowsTheEncodingAndTheFittedCells)
{
    const Params direct = params({"build.grug.grid_cells=512"});
    const uint32_t cube[3] = {512, 512, 512}, fitted[3] = {319, 317, 495};
    EXPECT_EQ(tableEstimateBytes(direct.grugBuild, cube, 2), 512ull * 512 * 512 * 4);
    EXPECT_EQ(tableEstimateBytes(direct.grugBuild, fitted, 2), 319ull * 317 * 495 * 4);
    const Params brick = params({"build.grug.grid_cells=512", "build.grug.table=brick", "build.grug.table_brick=8"});
    EXPECT_EQ(tableEstimateBytes(brick.grugBuild, cube, 2), (64ull * 64 * 64 + 2ull * 8 * 512 * 512) * 4);
    EXPECT_EQ(tableEstimateBytes(brick.grugBuild, fitted, 3), (40ull * 40 * 62 + 3ull * 8 * 317 * 495) * 4);

    // grid_cells = 1024: direct takes 4.3 GB, refused under 1000 MB; brick is not.
    RunShape s;
    s.grug = true;
    s.pixels = 64;
    s.buildThreads = 2;
    const Params big = params({"build.grug.grid_cells=1024"});
    expectNames(failure(big, s, memoryBound(1000, 0)), {"build.grug.grid_cells = 1024", "build.grug.table = \"direct\"",
                                                        "build.grug.table = \"brick\"", "run.max_memory_mb"});
    EXPECT_EQ(failure(params({"build.grug.grid_cells=1024", "build.grug.table=brick"}), s, memoryBound(1000, 0)), "");
    // A bounds grid: unknown before the scene (nothing counted), then its real cells.
    const Params bounds = params({"build.grug.grid_cells=1024", "build.grug.grid_fit=bounds"});
    EXPECT_EQ(failure(bounds, s, memoryBound(1000, 0)), "") << "the cells are known only from the scene";
    s.cells[0] = 1024;
    s.cells[1] = 1024;
    s.cells[2] = 100;
    EXPECT_EQ(failure(bounds, s, memoryBound(1000, 0)), "") << "1024 x 1024 x 100 cells: 419 MB";
    s.cells[2] = 300;
    expectNames(failure(bounds, s, memoryBound(1000, 0)), {"grid_fit = \"bounds\": 1024 x 1024 x 300 cells"});
}

TEST(MemoryBudget, RefusalNamesTheKeysToChange)
{
    RunShape frame;
    frame.schemes = 2;
    frame.grug = true;
    frame.pixels = 16384ull * 16384ull;
    const Params big = params({"workload.width=16384", "workload.height=16384"});
    expectNames(failure(big, frame, memoryBound(4000, 0)),
                {"workload.width x workload.height = 16384 x 16384", "run.max_memory_mb = 4000"});
    EXPECT_EQ(failure(big, frame, memoryBound(20000, 0)), "") << "47 B x 2^28 pixels fit in 20 GB";

    RunShape rays;
    rays.timed = true;
    rays.cameraRays = false;
    rays.fileRays = 10000000;
    const Params lt = params({"run.mode=lt", "run.scheme=kd", "workload.rays_file=r.csv"});
    expectNames(failure(lt, rays, memoryBound(1000, 0)),
                {"workload.rays_file r.csv holds 10000000 rays", "run.mode = lt", "functional", "run.max_memory_mb"});
    rays.timed = false;
    EXPECT_EQ(failure(lt, rays, memoryBound(1000, 0)), "") << "streamed, ten million rays fit in 1 GB";

    RunShape table;
    table.grug = true;
    table.pixels = 64;
    const Params grid = params({"build.grug.grid_cells=1024"});
    expectNames(failure(grid, table, memoryBound(1000, 0)), {"build.grug.grid_cells = 1024", "run.max_memory_mb"});
}
