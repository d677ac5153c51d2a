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
    const MemoryEstimate f = estimateRunMemory(s, 64);
    EXPECT_EQ(f.bytesPerPixel, 12u + 4 + 4 + 12 + 2 * 4 + 7u) << "colour, depth, id, normal, a reads layer each, PNG";
    EXPECT_EQ(f.frameBytes, 1000 * f.bytesPerPixel);
    EXPECT_EQ(f.rayBytes, 0u) << "a functional run streams its rays";
    EXPECT_EQ(f.bufferBytes, kStreamChunkRays * kStreamBytesPerJob * 2);
    EXPECT_EQ(f.tableBytes, 0u);
    s.timed = true;
    s.grug = true;
    const MemoryEstimate t = estimateRunMemory(s, 64);
    EXPECT_EQ(t.bytesPerPixel, f.bytesPerPixel + 2 * 4) << "a cycles layer per scheme";
    EXPECT_GT(t.bytesPerRay, 2 * (sizeof(RayJob) + kTimedResultBytes)) << "each machine holds a job and a result";
    EXPECT_EQ(t.rayBytes, 1000 * t.bytesPerRay);
    EXPECT_EQ(t.tableBytes, 64u * 64 * 64 * 4);
    s.cameraRays = false;
    s.pixels = 0;
    s.fileRays = 10000000;
    EXPECT_EQ(estimateRunMemory(s, 64).rayBytes, 10000000 * t.bytesPerRay);
    s.timed = false;
    EXPECT_EQ(estimateRunMemory(s, 64).rayBytes, 0u) << "ten million streamed rays cost nothing per ray";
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
