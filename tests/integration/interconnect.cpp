// The interconnect in a harness: exact unloaded latency, one grant per cycle,
// round-robin fairness.
#include <gtest/gtest.h>

#include "Harness.h"
#include "Interconnect.h"

using namespace grug;

namespace {
InterconnectConfig cfg()
{
    InterconnectConfig c;
    c.periodPs = 1000;
    c.bytesPerCycle = 16;
    c.latencyCycles = 4;
    return c;
}
} // namespace

TEST(Interconnect, UnloadedLatencyIsExact)
{
    Interconnect noc("noc", cfg(), 1);
    test::FixedTarget mem("mem", 10000);
    test::TestInitiator a("a", {{0, 0x1000, 64, Region::KdNodes}});
    a.socket.bind(noc.tSocket);
    noc.iSocket.bind(mem.socket);
    sc_core::sc_start();
    // 4 cycles there, 10 ns in memory, 64 B / 16 B per cycle = 4 cycles back, 4 cycles latency.
    EXPECT_EQ(a.donePs[0], uint64_t(4 + 10 + 4 + 4) * 1000);
    EXPECT_EQ(a.data[0][5], uint8_t(0x1000 + 5));
}

TEST(Interconnect, RequestersSerialiseOneGrantPerCycleRoundRobin)
{
    const uint32_t n = 4;
    Interconnect noc("noc", cfg(), n);
    test::FixedTarget mem("mem", 0);
    std::vector<std::unique_ptr<test::TestInitiator>> inits;
    for (uint32_t i = 0; i < n; ++i) {
        inits.push_back(std::make_unique<test::TestInitiator>(("i" + std::to_string(i)).c_str(),
                                                              std::vector<test::HarnessRead>{{0, 0x100 * i, 16}}));
        inits.back()->socket.bind(noc.tSocket);
    }
    noc.iSocket.bind(mem.socket);
    sc_core::sc_start();
    std::vector<uint64_t> done;
    for (auto& i : inits) done.push_back(i->donePs[0]);
    std::sort(done.begin(), done.end());
    for (uint32_t k = 0; k < n; ++k) EXPECT_EQ(done[k], (uint64_t(4 + 1 + 4) + k) * 1000) << k;
}

TEST(Interconnect, LtContentionOffGivesUnloadedLatency)
{
    InterconnectConfig c = cfg();
    c.ltContention = false;
    Interconnect noc("noc", c, 2);
    test::FixedTarget mem("mem", 0);
    test::TestInitiator a("a", {{0, 0, 16}, {0, 16, 16}}, true), b("b", {{0, 32, 16}}, true);
    a.socket.bind(noc.tSocket);
    b.socket.bind(noc.tSocket);
    noc.iSocket.bind(mem.socket);
    sc_core::sc_start();
    EXPECT_EQ(a.donePs[0], uint64_t(4 + 1 + 4) * 1000);
    EXPECT_EQ(b.donePs[0], uint64_t(4 + 1 + 4) * 1000);
}
