// CoreEngine's shared units under the two call orders the timed modes produce: AT
// delivers responses in time order, LT in issue order (a later response first).
// Both must give the same schedule: the ALU and the DDA are booked on calendars.
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "CoreEngine.h"

using namespace grug;

namespace {

// A kernel that reads `reads` times; each response costs `work` triangle tests.
class FakeKernel : public Kernel {
public:
    FakeKernel(uint32_t reads, uint32_t work) : m_reads(reads), m_work(work) {}
    void start(const Ray&, Query) override
    {
        m_left = m_reads;
        m_req = {0x1000, 4, Region::KdNodes};
    }
    bool done() const override { return m_left == 0; }
    const MemRequest& request() const override { return m_req; }
    void supply(const uint8_t*) override
    {
        m_ops.triTests += m_work;
        --m_left;
    }
    const Hit& hit() const override { return m_hit; }

private:
    uint32_t m_reads, m_work, m_left = 0;
    MemRequest m_req;
    Hit m_hit;
};

struct Rig {
    CoreTiming t;
    std::unique_ptr<RaySource> rays;
    std::unique_ptr<CoreEngine> engine;
    explicit Rig(uint32_t slots)
    {
        t.raysInFlight = slots;
        t.cyclesRaySetup = 0;
        t.cyclesTriangle = 1;
        std::vector<RayJob> jobs(slots);
        for (RayJob& j : jobs) j.ray.d = {1, 0, 0};
        rays = std::make_unique<RaySource>(jobs, nullptr);
        engine = std::make_unique<CoreEngine>(
            t, [] { return std::make_unique<FakeKernel>(2, 10); }, *rays);
        engine->begin();
    }
    CoreEngine::Issue issueNext()
    {
        CoreEngine::Issue is;
        EXPECT_TRUE(engine->peek(is));
        engine->issued(is.slot);
        return is;
    }
};

const uint8_t kData[4] = {};

} // namespace

TEST(CoreEngine, LateResponseDeliveredFirstDoesNotDelayAnEarlierOne)
{
    for (bool ltOrder : {false, true}) {
        Rig r(2);
        const CoreEngine::Issue a = r.issueNext(), b = r.issueNext();
        ASSERT_EQ(a.timePs, 0u);
        ASSERT_EQ(b.timePs, 0u);
        // a's response arrives at 60 ns, b's at 30 ns; each starts 10 cycles of work.
        if (ltOrder) {
            r.engine->respond(a.slot, 60000, kData);
            r.engine->respond(b.slot, 30000, kData);
        } else {
            r.engine->respond(b.slot, 30000, kData);
            r.engine->respond(a.slot, 60000, kData);
        }
        const CoreEngine::Issue first = r.issueNext(), second = r.issueNext();
        EXPECT_EQ(first.slot, b.slot) << (ltOrder ? "LT order" : "AT order");
        EXPECT_EQ(first.timePs, 40000u) << "b's work runs 30..40 ns on the idle ALU";
        EXPECT_EQ(second.slot, a.slot);
        EXPECT_EQ(second.timePs, 70000u);
    }
}

TEST(CoreEngine, OverlappingWorkStillSerialisesOnTheAlu)
{
    Rig r(2);
    const CoreEngine::Issue a = r.issueNext(), b = r.issueNext();
    r.engine->respond(a.slot, 35000, kData); // 35..45 ns
    r.engine->respond(b.slot, 30000, kData); // would be 30..40: overlaps, so it waits
    const CoreEngine::Issue first = r.issueNext(), second = r.issueNext();
    EXPECT_EQ(first.slot, a.slot);
    EXPECT_EQ(first.timePs, 45000u);
    EXPECT_EQ(second.slot, b.slot);
    EXPECT_EQ(second.timePs, 55000u) << "one ALU: b's 10 cycles follow a's";
}

// Rays that need no read (they miss the scene's box) finish as they start, and the
// slot takes the next ray at once. A 1080p frame has runs of hundreds of thousands
// of them: this once recursed per ray and overflowed the stack (SIGSEGV).
TEST(CoreEngine, LongRunsOfRaysWithoutReadsDoNotRecurse)
{
    CoreTiming t;
    t.raysInFlight = 1;
    t.cyclesRaySetup = 3;
    const size_t n = 2'000'000;
    std::vector<RayJob> jobs(n);
    for (RayJob& j : jobs) j.ray.d = {1, 0, 0};
    RaySource rays(jobs, nullptr);
    CoreEngine engine(
        t, [] { return std::make_unique<FakeKernel>(0, 0); }, rays);
    engine.begin();
    EXPECT_TRUE(rays.exhausted());
    EXPECT_EQ(engine.stats().rays, n);
    EXPECT_TRUE(engine.finished());
    // Each ray costs its setup on the ALU, one after the other.
    EXPECT_EQ(rays.results().back().endPs, n * 3 * t.corePeriodPs);
}

namespace {

// A GrUG-like kernel: every response is a group record whose exit is `cells` cells
// away (one group visited, `cells` DDA steps), read `groups` times.
class FakeGroupKernel : public Kernel {
public:
    FakeGroupKernel(uint32_t groups, uint32_t cells) : m_groups(groups), m_cells(cells) {}
    void start(const Ray&, Query) override
    {
        m_left = m_groups;
        m_req = {0x2000, 16, Region::GrugRecords};
    }
    bool done() const override { return m_left == 0; }
    const MemRequest& request() const override { return m_req; }
    void supply(const uint8_t*) override
    {
        ++m_ops.groupsVisited;
        ++m_ops.hashLookups;
        m_ops.ddaSteps += m_cells;
        --m_left;
    }
    const Hit& hit() const override { return m_hit; }

private:
    uint32_t m_groups, m_cells, m_left = 0;
    MemRequest m_req;
    Hit m_hit;
};

// DDA busy time of one ray crossing `groups` groups of `cells` cells each.
uint64_t ddaBusyPs(CoreTiming t, uint32_t groups, uint32_t cells)
{
    t.grug = true;
    t.raysInFlight = 1;
    std::vector<RayJob> jobs(1);
    jobs[0].ray.d = {1, 0, 0};
    RaySource rays(jobs, nullptr);
    CoreEngine engine(
        t, [&] { return std::make_unique<FakeGroupKernel>(groups, cells); }, rays);
    engine.begin();
    uint64_t now = 0;
    for (uint32_t i = 0; i < groups; ++i) {
        CoreEngine::Issue is;
        EXPECT_TRUE(engine.peek(is));
        engine.issued(is.slot);
        now = std::max(now, is.timePs) + 10000;
        engine.respond(is.slot, now, kData);
    }
    EXPECT_TRUE(engine.finished());
    EXPECT_EQ(engine.stats().groups, groups);
    EXPECT_EQ(engine.stats().ops.ddaSteps, uint64_t(groups) * cells) << "the counts do not depend on the mode";
    return engine.stats().ddaBusyPs;
}

} // namespace

// grug_unit.dda: the cell mode charges the cells stepped (dda_steps_per_cycle per
// cycle), the group mode a fixed cost per group crossed, however many cells.
TEST(CoreEngine, DdaModesChargeCellsOrGroups)
{
    CoreTiming t;
    t.corePeriodPs = 1000;
    t.ddaInitCycles = 4;
    t.ddaStepsPerCycle = 1;
    EXPECT_EQ(ddaBusyPs(t, 3, 40), 3u * (4 + 40) * 1000);
    t.ddaStepsPerCycle = 3;
    EXPECT_EQ(ddaBusyPs(t, 3, 40), 3u * (4 + 14) * 1000) << "ceil(40 / 3) = 14 cycles per group";
    t.ddaGroup = true;
    t.ddaGroupCycles = 8;
    EXPECT_EQ(ddaBusyPs(t, 3, 40), 3u * (4 + 8) * 1000);
    EXPECT_EQ(ddaBusyPs(t, 3, 400), 3u * (4 + 8) * 1000) << "the group mode does not see the cells";
    t.ddaGroupCycles = 0;
    EXPECT_EQ(ddaBusyPs(t, 2, 400), 2u * 4 * 1000) << "0 cycles per group is allowed: the init alone";
}

namespace {

// A GrUG-like lookup: the table's reads `regions` (a direct entry; or a brick's entry,
// then its block's), then the group record, then done.
class FakeLookupKernel : public Kernel {
public:
    explicit FakeLookupKernel(std::vector<Region> table) : m_table(std::move(table)) {}
    void start(const Ray&, Query) override
    {
        m_step = 0;
        ++m_ops.hashLookups;
        m_req = {0x3000, 4, m_table[0]};
    }
    bool done() const override { return m_step > m_table.size(); }
    const MemRequest& request() const override { return m_req; }
    void supply(const uint8_t*) override
    {
        ++m_step;
        if (m_step < m_table.size())
            m_req = {0x4000, 4, m_table[m_step]};
        else if (m_step == m_table.size())
            m_req = {0x2000, 16, Region::GrugRecords};
        else
            ++m_ops.groupsVisited;
    }
    const Hit& hit() const override { return m_hit; }

private:
    std::vector<Region> m_table;
    size_t m_step = 0;
    MemRequest m_req;
    Hit m_hit;
};

// The issue times of a single ray's reads when each is answered 10 ns after it issues.
std::vector<CoreEngine::Issue> lookupIssues(const std::vector<Region>& table, uint32_t hashCycles)
{
    CoreTiming t;
    t.grug = true;
    t.raysInFlight = 1;
    t.cyclesRaySetup = 0;
    t.hashInitCycles = 0;
    t.hashCycles = hashCycles;
    std::vector<RayJob> jobs(1);
    jobs[0].ray.d = {1, 0, 0};
    RaySource rays(jobs, nullptr);
    CoreEngine engine(
        t, [&] { return std::make_unique<FakeLookupKernel>(table); }, rays);
    engine.begin();
    std::vector<CoreEngine::Issue> out;
    CoreEngine::Issue is;
    while (engine.peek(is)) {
        out.push_back(is);
        engine.issued(is.slot);
        engine.respond(is.slot, is.timePs + 10000, kData);
    }
    EXPECT_TRUE(engine.finished());
    return out;
}

} // namespace

// A brick table's second-level read depends on the first: it issues when the brick's
// entry is back, plus grug_unit.hash_cycles to form its address; the table memory
// serves both levels (Issue::table). A direct entry's record read issues at once.
TEST(CoreEngine, SecondTableReadIssuesHashCyclesAfterTheFirstReturns)
{
    const auto direct = lookupIssues({Region::HashTable}, 3);
    ASSERT_EQ(direct.size(), 2u);
    EXPECT_TRUE(direct[0].table);
    EXPECT_EQ(direct[0].timePs, 3000u) << "the first lookup: hash_init + hash cycles";
    EXPECT_FALSE(direct[1].table);
    EXPECT_EQ(direct[1].req.region, Region::GrugRecords);
    EXPECT_EQ(direct[1].timePs, 13000u) << "the record read follows the entry at once";

    const auto brick = lookupIssues({Region::TableBricks, Region::TableCells}, 3);
    ASSERT_EQ(brick.size(), 3u);
    EXPECT_TRUE(brick[0].table);
    EXPECT_EQ(brick[0].timePs, 3000u);
    EXPECT_TRUE(brick[1].table) << "the block is served by the table memory too";
    EXPECT_EQ(brick[1].req.region, Region::TableCells);
    EXPECT_EQ(brick[1].timePs, 13000u + 3000u) << "entry back at 13 ns, then hash_cycles";
    EXPECT_FALSE(brick[2].table);
    EXPECT_EQ(brick[2].timePs, 26000u) << "the record read follows the block's entry at once";

    const auto uniform = lookupIssues({Region::TableBricks}, 3);
    ASSERT_EQ(uniform.size(), 2u);
    EXPECT_EQ(uniform[1].timePs, 13000u) << "a uniform brick: as direct";
}
