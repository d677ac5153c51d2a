// AT results depend on the model only, not on the SystemC kernel's order of
// processes within an instant. The kernel orders same-time processes by its event
// heap, so an unrelated process that wakes now and then (here: a "noise" module
// doing nothing) reorders them; before the Sequencer this alone moved AT's total
// cycles by 0.3-0.7 % on paper-2009. Each variant runs in its own child process
// (one SystemC kernel per process); the parent compares the reports.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include "TimedRun.h"
#include "Txn.h"
#include "image/ImageBuilder.h"
#include "procedural/Procedural.h"
#include "rays/RayGen.h"

using namespace grug;

namespace {

// Wakes every periodPs until untilPs and does nothing else.
struct Noise : sc_core::sc_module {
    SC_HAS_PROCESS(Noise);
    Noise(const sc_core::sc_module_name& n, uint64_t periodPs, uint64_t untilPs)
        : sc_core::sc_module(n), m_period(periodPs), m_until(untilPs)
    {
        SC_METHOD(tick);
        sensitive << m_ev;
    }
    void tick()
    {
        if (nowPs() + m_period < m_until) m_ev.notify(ps(m_period));
    }
    sc_core::sc_event m_ev;
    uint64_t m_period, m_until;
};

// A small machine with full DRAM queues (so requests wait in the backlog) and the
// table in DRAM: the paths where same-time decisions meet. With `caches`, small L1s,
// an L2 and a table cache with few MSHRs (so misses merge and stall).
TimedSpec busyMachine(bool caches = false)
{
    TimedSpec s;
    s.mode = TimedMode::At;
    s.cores = 12;
    s.timing.raysInFlight = 8;
    s.dram.channels = 2;
    s.dram.queueDepth = 2;
    s.table.inDram = true;
    s.quiet = true;
    if (caches) {
        const uint64_t period = s.timing.corePeriodPs;
        s.l1 = {true, CacheGeometry::fromCapacity(2048, 64, 2, 2, 2 * period)};
        s.l2 = {true, CacheGeometry::fromCapacity(16384, 64, 4, 4, 12 * period)};
        s.tableCache = {true, CacheGeometry::fromCapacity(4096, 64, 4, 2, 2 * period)};
    }
    return s;
}

// Runs the machine in a child process and returns "report\nhits" of every scheme.
std::string runChild(const std::vector<Scheme>& schemes, uint64_t noisePs, bool caches = false)
{
    char path[] = "/tmp/grug_at_order_XXXXXX";
    const int fd = mkstemp(path);
    EXPECT_GE(fd, 0);
    close(fd);
    const pid_t pid = fork();
    if (pid == 0) {
        const Scene scene = makeProcedural("proc:room:3000:4");
        ImageBuildParams bp;
        bp.grug.log2Cells = 5;
        const MemoryImage img = buildImage(scene, bp);
        const std::vector<Ray> rays = primaryRays(chooseCamera(scene, "", 1.0f), 20, 16);
        std::unique_ptr<Noise> noise;
        if (noisePs) noise = std::make_unique<Noise>("noise", noisePs, 20'000'000);
        const auto timed = runTimed(img, schemes, rays, Query::Closest, busyMachine(caches));
        std::ofstream out(path);
        for (const auto& t : timed) {
            out << grug::stats::toJson(t.report).dump() << "\n";
            for (const Hit& h : t.hits) out << h.prim << ":" << h.t << " ";
            out << "\n";
        }
        out.close();
        _exit(out ? 0 : 1);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "child run failed, status " << status;
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    unlink(path);
    return ss.str();
}

} // namespace

TEST(AtOrder, NoiseProcessesDoNotChangeResults)
{
    const std::string quiet = runChild({Scheme::Kd, Scheme::Grug}, 0);
    ASSERT_NE(quiet.find("total_cycles"), std::string::npos);
    for (uint64_t p : {997u, 1013u, 250u})
        EXPECT_EQ(runChild({Scheme::Kd, Scheme::Grug}, p), quiet) << "noise every " << p << " ps";
}

TEST(AtOrder, OneSchemeAloneEqualsItsMachineBesideAnother)
{
    const std::string both = runChild({Scheme::Kd, Scheme::Grug}, 0);
    const std::string kd = runChild({Scheme::Kd}, 0);
    const std::string grug = runChild({Scheme::Grug}, 0);
    EXPECT_EQ(kd + grug, both);
}

TEST(AtOrder, NoiseProcessesDoNotMoveCaches)
{
    const std::string quiet = runChild({Scheme::Kd, Scheme::Grug}, 0, true);
    ASSERT_NE(quiet.find("mshr_stalls"), std::string::npos);
    for (uint64_t p : {997u, 250u})
        EXPECT_EQ(runChild({Scheme::Kd, Scheme::Grug}, p, true), quiet) << "noise every " << p << " ps";
}
