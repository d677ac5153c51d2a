// The table-memory kernel without SystemC, against hand-computed times (period
// 1 ns, 2 cycles latency, 4-byte entries): clock edges, bank mapping, a bank
// conflict, the port limit, LT bookings in out-of-order call order filling gaps,
// AT = LT for an in-order sequence, lookups in DRAM, and the stats counters.
#include <gtest/gtest.h>

#include <vector>

#include "TableKernel.h"

using namespace grug;

namespace {

TableMemoryConfig cfg(uint32_t banks, uint32_t ports, bool inDram = false)
{
    TableMemoryConfig c;
    c.inDram = inDram;
    c.periodPs = 1000;
    c.banks = banks;
    c.ports = ports;
    c.latencyCycles = 2;
    return c;
}

struct Access {
    uint64_t arrivePs, addr;
};

} // namespace

TEST(TableKernel, Rules)
{
    const TableKernel k(cfg(4, 2), 1);
    EXPECT_EQ(k.clockEdgePs(0), 0u);
    EXPECT_EQ(k.clockEdgePs(1), 1000u);
    EXPECT_EQ(k.clockEdgePs(1000), 1000u);
    EXPECT_EQ(k.clockEdgePs(1999), 2000u);
    // bank = (addr / 4) % banks
    EXPECT_EQ(k.bankOf(0), 0u);
    EXPECT_EQ(k.bankOf(3), 0u);
    EXPECT_EQ(k.bankOf(4), 1u);
    EXPECT_EQ(k.bankOf(12), 3u);
    EXPECT_EQ(k.bankOf(16), 0u);
    EXPECT_EQ(k.bankOf(4 * 4 * 1000 + 8), 2u);
    EXPECT_EQ(k.readyPs(3000), 5000u);
}

TEST(TableKernel, AccessesStartOnClockEdges)
{
    for (const bool lt : {false, true}) {
        TableKernel k(cfg(4, 2), 1);
        const uint64_t ready = lt ? k.ltReserve(1, 0, 0, 0) : k.reserve(1, 0, 0);
        EXPECT_EQ(ready, 1000u + 2000) << (lt ? "lt" : "at");
        EXPECT_EQ(k.wait().sumPs(), 999u) << "the wait runs to the edge";
        EXPECT_EQ(k.bankConflicts(), 0u);
    }
}

TEST(TableKernel, BankConflict)
{
    for (const bool lt : {false, true}) {
        TableKernel k(cfg(4, 2), 2);
        auto go = [&](uint64_t t, uint64_t addr, uint32_t unit) {
            return lt ? k.ltReserve(t, addr, unit, 0) : k.reserve(t, addr, unit);
        };
        EXPECT_EQ(go(0, 0, 0), 2000u);
        EXPECT_EQ(go(0, 16, 1), 3000u) << "bank 0 again: one cycle later although a port is free";
        EXPECT_EQ(go(1000, 4, 1), 3000u) << "bank 1 is free, and a port";
        EXPECT_EQ(k.bankConflicts(), 1u) << (lt ? "lt" : "at");
        EXPECT_EQ(k.accessesPerBank(), (std::vector<uint64_t>{2, 1, 0, 0}));
        EXPECT_EQ(k.waitOfUnit(0).sumPs(), 0u);
        EXPECT_EQ(k.waitOfUnit(1).sumPs(), 1000u);
    }
}

TEST(TableKernel, PortLimit)
{
    for (const bool lt : {false, true}) {
        TableKernel k(cfg(4, 1), 1);
        auto go = [&](uint64_t t, uint64_t addr) { return lt ? k.ltReserve(t, addr, 0, 0) : k.reserve(t, addr, 0); };
        EXPECT_EQ(go(0, 0), 2000u);
        EXPECT_EQ(go(0, 4), 3000u) << "another bank, but the one port is taken";
        EXPECT_EQ(go(500, 8), 4000u) << "edge 1000, port free at 2000";
        EXPECT_EQ(k.wait().sumPs(), 1000u + 1500);
        EXPECT_EQ(k.accessesPerBank(), (std::vector<uint64_t>{1, 1, 1, 0}));
    }
}

// An access waiting for its bank takes the port that frees last by then, not the
// earliest-free one, which a later access to a free bank may use meanwhile. Two
// ports, four banks: A and B to bank 0 at 0 (B waits for the bank until 1000), C to
// bank 1 at 0. Earliest-free, B took port 1 (free at 0) and C waited for port 0 (free
// at 1000); best fit, B takes port 0 (free at 1000, by B's start) and C starts at 0,
// as LT's calendars place it.
TEST(TableKernel, AnAccessWaitingForItsBankLeavesAnIdlePortToOthers)
{
    TableKernel at(cfg(4, 2), 1), lt(cfg(4, 2), 1);
    const std::vector<Access> in = {{0, 0}, {0, 16}, {0, 4}};
    std::vector<uint64_t> atReady, ltReady;
    for (const Access& a : in) {
        atReady.push_back(at.reserve(a.arrivePs, a.addr, 0));
        ltReady.push_back(lt.ltReserve(a.arrivePs, a.addr, 0, 0));
    }
    EXPECT_EQ(atReady, (std::vector<uint64_t>{2000, 3000, 2000})) << "C starts at its edge, a port being idle";
    EXPECT_EQ(ltReady, atReady);
    EXPECT_EQ(at.wait().sumPs(), 1000u) << "only B waits, for its bank";
    // With no port free by the bank's time, the one that frees first.
    TableKernel one(cfg(4, 2), 1);
    for (uint64_t addr : {0, 4, 8}) one.reserve(0, addr, 0);
    EXPECT_EQ(one.reserve(0, 12, 0), 3000u) << "ports free at 2000 and 1000, none by 0: the fourth starts at 1000";
}

// AT counts a conflict when the bank was busy at the access's edge; LT when the
// access could not start at its edge, for a busy bank or for want of a port.
TEST(TableKernel, BankConflictsCountedAtByBankLtByAnyDelay)
{
    TableKernel at(cfg(4, 1), 1), lt(cfg(4, 1), 1);
    for (uint64_t addr : {0, 4, 8}) {
        at.reserve(0, addr, 0);
        lt.ltReserve(0, addr, 0, 0);
    }
    EXPECT_EQ(at.bankConflicts(), 0u);
    EXPECT_EQ(lt.bankConflicts(), 2u);
    EXPECT_EQ(at.wait().sumPs(), lt.wait().sumPs());
}

TEST(TableKernel, LtOutOfOrderFillsGaps)
{
    TableKernel k(cfg(1, 1), 1);
    EXPECT_EQ(k.ltReserve(5000, 0, 0, 0), 7000u); // a unit far ahead books first
    EXPECT_EQ(k.ltReserve(2000, 0, 0, 0), 4000u); // an earlier access is not queued behind it
    EXPECT_EQ(k.ltReserve(4500, 0, 0, 0), 8000u); // edge 5000 is taken: 6000
    EXPECT_EQ(k.ltReserve(3001, 0, 0, 0), 6000u); // edge 4000 is free
    EXPECT_EQ(k.wait().sumPs(), 1500u + 999);
    EXPECT_EQ(k.bankConflicts(), 1u);
    // AT, called in the same order, queues each behind the last booking.
    TableKernel at(cfg(1, 1), 1);
    EXPECT_EQ(at.reserve(5000, 0, 0), 7000u);
    EXPECT_EQ(at.reserve(2000, 0, 0), 8000u);
}

TEST(TableKernel, AtAndLtAgreeOnAnInOrderSequence)
{
    // Two ports, four banks; arrivals in time order, with a port wait (the third)
    // and a bank conflict (the fifth, bank 0 after the fourth).
    const std::vector<Access> in = {{0, 0}, {0, 4}, {0, 8}, {1200, 0}, {1500, 16}, {2100, 12}};
    const std::vector<uint64_t> want = {2000, 2000, 3000, 4000, 5000, 5000};
    TableKernel at(cfg(4, 2), 1), lt(cfg(4, 2), 1);
    std::vector<uint64_t> atReady, ltReady;
    for (const Access& a : in) {
        atReady.push_back(at.reserve(a.arrivePs, a.addr, 0));
        ltReady.push_back(lt.ltReserve(a.arrivePs, a.addr, 0, a.arrivePs));
    }
    EXPECT_EQ(atReady, want);
    EXPECT_EQ(ltReady, want);
    EXPECT_EQ(at.wait().sumPs(), lt.wait().sumPs());
    EXPECT_EQ(at.wait().sumPs(), 0u + 0 + 1000 + 800 + 1500 + 900);
    EXPECT_EQ(at.accessesPerBank(), lt.accessesPerBank());
}

TEST(TableKernel, LookupsInDramCountWaitsOnly)
{
    TableKernel k(cfg(4, 2, true), 2);
    k.dramLookup(1, 3000);
    k.dramLookup(1, 0);
    EXPECT_EQ(k.accesses(), 2u);
    EXPECT_EQ(k.waitOfUnit(0).count(), 0u);
    EXPECT_EQ(k.waitOfUnit(1).count(), 2u);
    EXPECT_EQ(k.waitOfUnit(1).sumPs(), 3000u);
    const nlohmann::json s = stats::toJson(k.report());
    EXPECT_EQ(s["organisation"], "dram");
    EXPECT_EQ(s["bank_conflicts"], 0u);
    EXPECT_EQ(s["accesses_per_bank"], (std::vector<uint64_t>{0, 0, 0, 0}));
}

TEST(TableKernel, Stats)
{
    TableKernel k(cfg(2, 1), 3);
    k.reserve(0, 0, 0);   // bank 0 at 0
    k.reserve(0, 8, 2);   // bank 0 again: 1000, a conflict
    k.reserve(100, 4, 2); // bank 1, edge 1000, port free at 2000
    const nlohmann::json s = stats::toJson(k.report());
    EXPECT_EQ(s["organisation"], "sram");
    EXPECT_EQ(s["accesses"], 3u);
    EXPECT_EQ(s["bank_conflicts"], 1u);
    EXPECT_EQ(s["accesses_per_bank"], (std::vector<uint64_t>{2, 1}));
    EXPECT_EQ(s["wait"]["count"], 3u);
    EXPECT_DOUBLE_EQ(s["wait"]["total_ns"].get<double>(), 1.0 + 1.9);
    ASSERT_EQ(s["wait_per_unit"].size(), 3u);
    EXPECT_EQ(s["wait_per_unit"][0]["count"], 1u);
    EXPECT_EQ(s["wait_per_unit"][1]["count"], 0u);
    EXPECT_EQ(s["wait_per_unit"][2]["count"], 2u);
    EXPECT_DOUBLE_EQ(s["wait_per_unit"][2]["max_ns"].get<double>(), 1.9);
}
