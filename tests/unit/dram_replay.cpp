// Request traces and their replay: the recorder's format, order, window and bound;
// the reader's errors; how lines join into requests; and replays of synthetic traces
// against hand-computed figures (a stream within one row, a bank-conflict ping-pong,
// a four-activate burst held back by tFAW), on the shipped DDR4 device file.
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "AddressDecoder.h"
#include "Config.h"
#include "DramReplay.h"
#include "DramTestUtil.h"
#include "DramTrace.h"
#include "Params.h"
#include "geometry/Error.h"
#include "TestSupport.h"

using namespace grug;
using namespace grug::dramtest;
namespace fs = std::filesystem;

namespace {

fs::path sourceDir()
{
    return grug::test::sourceDir();
}

// The shipped DDR4-2400 x16 device, through dram.import as a run reads it.
DramConfig ddr4File()
{
    Config c;
    c.set("dram.import", "\"" + (sourceDir() / "configs" / "dram" / "ddr4-2400-x16.ini").string() + "\"");
    c.set("dram.refresh", "false"); // the closed forms below leave refresh out
    return Params::fromConfig(c).dram.toConfig();
}

std::string traceLine(uint64_t addr, uint64_t cycle)
{
    char buf[64];
    std::snprintf(buf, sizeof buf, "0x%llX READ %llu\n", (unsigned long long)addr, (unsigned long long)cycle);
    return buf;
}

DramReplayResult replayText(const DramConfig& c, const std::string& text, uint32_t maxRequestBytes = 0)
{
    return replayAt(c, requestsFromTrace(parseDramTrace(text, "t.trace"), c, maxRequestBytes, "t.trace"));
}

double meanPs(const std::vector<uint64_t>& v)
{
    return summariseLatency(v).meanPs;
}

} // namespace

TEST(DramTrace, OneLinePerBurstSortedByCycleOnTheNextEdge)
{
    const DramConfig c = oneChannel(); // 32 B bursts, 909 ps clock
    const uint64_t tck = c.clockPs();
    DramTraceRecorder r(c, 0, kNeverPs, 1 << 20);
    r.record(0x100 + 30, 40, 5 * tck + 1); // 3 bursts (0x100, 0x120, 0x140) at cycle 6
    r.record(0x40, 8, 2 * tck);            // booked later, arrived earlier: sorted first
    EXPECT_EQ(r.text(), traceLine(0x40, 2) + traceLine(0x100, 6) + traceLine(0x120, 6) + traceLine(0x140, 6));
    EXPECT_EQ(r.lines(), 4u);
    EXPECT_EQ(r.maxRequestBytes(), 40u);
    EXPECT_DOUBLE_EQ(r.arrivalOffsetMeanPs(), double(tck - 1) / 2.0);
    const auto lines = parseDramTrace(r.text(), "t");
    ASSERT_EQ(lines.size(), 4u);
    EXPECT_EQ(lines[3].addr, 0x140u);
    EXPECT_EQ(lines[3].cycle, 6u);
}

TEST(DramTrace, WindowAndBoundKeepATruePrefixInTime)
{
    const DramConfig c = oneChannel();
    const uint64_t tck = c.clockPs();
    DramTraceRecorder w(c, 10 * tck, 20 * tck, 1 << 20);
    for (uint64_t t = 0; t < 30; ++t) w.record(t * 32, 32, t * tck);
    EXPECT_EQ(w.lines(), 10u);
    EXPECT_EQ(parseDramTrace(w.text(), "t").front().cycle, 10u);
    // Bound of three lines' text: the fourth line trips it and the trace stops at its
    // cycle; a late booking that arrived before the cut still fits, one after does not.
    const uint64_t line = traceLine(0x20, 1).size();
    DramTraceRecorder b(c, 0, kNeverPs, 3 * line);
    for (uint64_t t = 1; t <= 5; ++t) b.record(0x20, 32, t * tck);
    b.record(0x20, 32, 2 * tck);
    b.record(0x20, 32, 9 * tck);
    EXPECT_TRUE(b.truncated());
    EXPECT_EQ(b.cutCycle(), 4u);
    const auto kept = parseDramTrace(b.text(), "t");
    ASSERT_EQ(kept.size(), 4u);
    EXPECT_EQ(kept.back().cycle, 3u);
}

TEST(DramTrace, MalformedLinesAndWritesNameTheLine)
{
    const auto error = [](const std::string& text) {
        try {
            parseDramTrace(text, "t.trace");
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_EQ(parseDramTrace("# comment\n\n0x10 READ 3\n", "t").size(), 1u);
    EXPECT_NE(error("0x10 READ 1\n0x20 WRITE 2\n").find("t.trace:2: WRITE"), std::string::npos);
    EXPECT_NE(error("0x10 READ\n").find("t.trace:1:"), std::string::npos);
    EXPECT_NE(error("0xZZ READ 1\n").find("address"), std::string::npos);
    EXPECT_NE(error("0x10 READ -1\n").find("cycle"), std::string::npos);
    EXPECT_NE(error("0x10 FETCH 1\n").find("READ or WRITE"), std::string::npos);
    EXPECT_NE(error("0x10 READ 1 extra\n").find("t.trace:1:"), std::string::npos);
    const DramConfig c = oneChannel();
    try {
        requestsFromTrace(parseDramTrace("0x0 READ 5\n0x40 READ 4\n", "t.trace"), c, 0, "t.trace");
        ADD_FAILURE() << "unsorted trace accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("t.trace:2:"), std::string::npos) << e.what();
    }
}

TEST(DramTrace, ARequestsBurstsJoinAgainUpToItsSize)
{
    const DramConfig c = oneChannel(); // 32 B bursts
    const std::string text =
        traceLine(0x100, 6) + traceLine(0x120, 6) + traceLine(0x140, 6) + traceLine(0x160, 6) + traceLine(0x180, 7);
    const auto lines = parseDramTrace(text, "t");
    // Up to 40 B: at most three bursts per request; the next cycle starts anew.
    const auto joined = requestsFromTrace(lines, c, 40, "t");
    ASSERT_EQ(joined.size(), 3u);
    EXPECT_EQ(joined[0].bytes, 96u);
    EXPECT_EQ(joined[1].bytes, 32u);
    EXPECT_EQ(joined[2].arrivalPs, 7 * c.clockPs());
    EXPECT_EQ(requestsFromTrace(lines, c, 0, "t").size(), 5u); // DRAMsim3's reading
}

TEST(DramReplay, TheImportedDdr4FileHasItsClosedFormIdleLatency)
{
    const DramConfig c = ddr4File();
    EXPECT_EQ(c.clockPs(), 833u);
    const DramReplayResult r = replayText(c, traceLine(0x12340, 100));
    ASSERT_EQ(r.latencyPs.size(), 1u);
    EXPECT_EQ(r.latencyPs[0], uint64_t(17 + 17 + 4) * 833); // tRCD + CL + BL8 on a x64 bus
}

// A stream within one row: one ACT, then reads back to back on the data bus.
TEST(DramReplay, AStreamWithinOneRowHitsAndFillsTheBus)
{
    const DramConfig c = ddr4File();
    const AddressDecoder d(c);
    std::string text;
    const int n = 64;
    for (int i = 0; i < n; ++i) text += traceLine(d.encode({0, 3, 77, uint32_t(i)}), 0);
    const DramReplayResult r = replayText(c, text);
    EXPECT_EQ(r.stats.rowEmpties, 1u);
    EXPECT_EQ(r.stats.rowHits, uint64_t(n - 1));
    // RDs at tRCD, then every tCCD_L = 6 clocks (one bank group), each burst 4 clocks on the bus.
    const uint64_t lastRd = 17 + uint64_t(n - 1) * 6;
    EXPECT_EQ(r.lastFinishPs, (lastRd + 17 + 4) * 833);
    const double gbps = double(n * 64) / (double(r.lastFinishPs) * 1e-12) * 1e-9;
    EXPECT_NEAR(double(r.bytes) / (double(r.lastFinishPs - r.firstArrivalPs) * 1e-12) * 1e-9, gbps, 1e-9);
    EXPECT_EQ(r.bytes, uint64_t(n) * 64);
}

// Two rows of one bank in turn, each request arriving after the last has finished:
// every access after the first is a row miss costing tRP + tRCD + CL + burst.
TEST(DramReplay, ABankConflictPingPongMissesEveryTime)
{
    const DramConfig c = ddr4File();
    const AddressDecoder d(c);
    std::string text;
    const int n = 20;
    const uint64_t gap = 200; // clocks: more than tRAS + tRP + tRCD + CL + burst
    for (int i = 0; i < n; ++i) text += traceLine(d.encode({0, 5, uint64_t(100 + i % 2), 0}), uint64_t(i) * gap);
    const DramReplayResult r = replayText(c, text);
    EXPECT_EQ(r.stats.rowEmpties, 1u);
    EXPECT_EQ(r.stats.rowMisses, uint64_t(n - 1));
    EXPECT_EQ(r.stats.rowHits, 0u);
    EXPECT_EQ(r.latencyPs[0], uint64_t(17 + 17 + 4) * 833);
    for (int i = 1; i < n; ++i) EXPECT_EQ(r.latencyPs[size_t(i)], uint64_t(17 + 17 + 17 + 4) * 833) << i;
    EXPECT_EQ(r.lastFinishPs, (uint64_t(n - 1) * gap + 17 + 17 + 17 + 4) * 833);
}

// Five activates at once to banks of alternating groups: tRRD_S 7 / tRRD_L 8 space
// them at 0, 7, 14, 21, and tFAW = 36 holds the fifth until 36.
TEST(DramReplay, AFourActivateBurstIsHeldBackByTfaw)
{
    const DramConfig c = ddr4File();
    ASSERT_EQ(c.bankGroups, 2u);
    const AddressDecoder d(c);
    std::string text;
    for (uint32_t bank : {0u, 4u, 1u, 5u, 2u}) text += traceLine(d.encode({0, bank, 9, 0}), 0);
    const DramReplayResult r = replayText(c, text);
    const uint64_t read = 17 + 17 + 4;
    const uint64_t acts[] = {0, 7, 14, 21, 36};
    for (size_t i = 0; i < 5; ++i) EXPECT_EQ(r.latencyPs[i], (acts[i] + read) * 833) << i;
    EXPECT_DOUBLE_EQ(meanPs(r.latencyPs), (0 + 7 + 14 + 21 + 36) / 5.0 * 833 + double(read * 833));
    DramConfig noFaw = c;
    noFaw.tFaw = 0;
    EXPECT_EQ(replayText(noFaw, text).latencyPs[4], (28 + read) * 833); // tRRD alone: 21 + 7
}

// Below saturation LT's calendars come close to AT's latencies on a replay, with the
// rules on and off (measured: equal with the rules off; 5.2 % above with them on at one
// request per 10 clocks: the two order their commands differently, as in
// DramRules.IdleRequestsCostTheSameInLtAndAt). Past saturation, with AT's latency in
// microseconds, LT finds row hits among bookings far beyond the controller queue AT
// can see (docs/DRAM.md says so).
TEST(DramReplay, LtReplaysAnUnsaturatedStreamAsAtDoes)
{
    for (bool rules : {false, true})
        for (uint64_t gap : {10, 20}) {
            DramConfig c = ddr4File();
            if (!rules) c.tCcdL = c.tCcdS = c.tRrdS = c.tRrdL = c.tFaw = c.tRtp = 0;
            const AddressDecoder d(c);
            std::string text;
            for (int i = 0; i < 2000; ++i)
                text += traceLine(d.encode({0, uint32_t(i * 7 % 8), uint64_t(i / 16 % 3), uint32_t(i % 64)}),
                                  uint64_t(i) * gap);
            const auto reqs = requestsFromTrace(parseDramTrace(text, "t"), c, 0, "t");
            const DramReplayResult at = replayAt(c, reqs), lt = replayLt(c, reqs);
            EXPECT_EQ(lt.bytes, at.bytes);
            EXPECT_NEAR(meanPs(lt.latencyPs) / meanPs(at.latencyPs), 1.0, 0.06) << rules << " " << gap;
            EXPECT_EQ(lt.stats.rowHits, at.stats.rowHits) << rules << " " << gap;
            EXPECT_GE(at.stats.rowHits, 1000u);
        }
}

// Two requests that meet by chance (same cycle, adjacent bursts) would join under the
// rule; the recorder names the line where the second starts, and the replay splits there.
TEST(DramTrace, SplitLinesRebuildRequestsThatMetByChance)
{
    const DramConfig c = oneChannel(); // 32 B bursts
    const uint64_t tck = c.clockPs();
    DramTraceRecorder r(c, 0, kNeverPs, 1 << 20);
    r.record(0x100, 32, 3 * tck); // one burst
    r.record(0x120, 64, 3 * tck); // two more, adjacent, same cycle
    r.record(0x200, 64, 4 * tck); // a two-burst request: joined, no split
    const DramTraceRecorder::Output out = r.output();
    EXPECT_EQ(out.splitLines, std::vector<uint64_t>{2});
    const auto lines = parseDramTrace(out.text, "t");
    const auto rebuilt = requestsFromTrace(lines, c, r.maxRequestBytes(), "t", out.splitLines);
    ASSERT_EQ(rebuilt.size(), 3u);
    EXPECT_EQ(rebuilt[0].bytes, 32u);
    EXPECT_EQ(rebuilt[1].bytes, 64u);
    EXPECT_EQ(rebuilt[2].bytes, 64u);
    EXPECT_EQ(requestsFromTrace(lines, c, r.maxRequestBytes(), "t").size(), 2u); // the rule alone joins the first two
}
