// The DRAM timing model against closed-form expectations, in the way Ramulator 2
// checks its models: unloaded latencies, row hit/miss/empty costs, bank
// serialisation and overlap, peak bandwidth, scheduler order, page policy, the
// fixed and loosely-timed models, determinism, the address map and the config.
#include <algorithm>
#include <map>
#include <random>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "AddressDecoder.h"
#include "ControllerQueue.h"
#include "DramChannel.h"
#include "DramConfig.h"
#include "DramFrontEnd.h"
#include "DramModel.h"
#include "DramReservation.h"
#include "DramTestUtil.h"
#include "geometry/Error.h"

using namespace grug;

using namespace grug::dramtest;

TEST(DramModel, IdleReadCostsActivateReadBurst)
{
    const DramConfig c = oneChannel();
    for (uint64_t arrival : {uint64_t(0), clocks(c, 1000)}) {
        DramModel m(c);
        const auto done = drive(m, {req(1, at(m, 3, 17), arrival)});
        EXPECT_EQ(done[0].finishPs, arrival + clocks(c, idleClocks(c)));
        EXPECT_EQ(m.stats().rowEmpties, 1u);
    }
    // Off the clock grid the first command waits for the next edge.
    DramModel m(c);
    const auto done = drive(m, {req(1, 0, 1)});
    EXPECT_EQ(done[0].finishPs, clocks(c, 1 + idleClocks(c)));
}

TEST(DramModel, RowHitCostsCasAndBurst)
{
    const DramConfig c = oneChannel();
    const uint64_t first = clocks(c, idleClocks(c));
    {
        DramModel m(c); // spaced: the hit finds the row open and the buses idle
        const auto done = drive(m, {req(1, at(m, 2, 5, 0), 0), req(2, at(m, 2, 5, 9), first)});
        EXPECT_EQ(done[1].finishPs - done[1].arrivalPs, clocks(c, c.tCl + c.tBurst));
        EXPECT_EQ(m.stats().rowHits, 1u);
    }
    {
        DramModel m(c); // back to back: one burst later on the data bus
        const auto done = drive(m, {req(1, at(m, 2, 5, 0), 0), req(2, at(m, 2, 5, 9), 0)});
        EXPECT_EQ(done[1].finishPs, first + clocks(c, c.tBurst));
    }
}

TEST(DramModel, RowMissCostsPrechargeActivateRead)
{
    const DramConfig c = oneChannel();
    ASSERT_GE(c.tRas, c.tRcd + c.tBurst);
    {
        DramModel m(c); // spaced beyond tRAS: PRE issues on arrival
        const uint64_t later = clocks(c, 100);
        const auto done = drive(m, {req(1, at(m, 4, 1), 0), req(2, at(m, 4, 2), later)});
        EXPECT_EQ(done[1].finishPs - later, clocks(c, c.tRp + c.tRcd + c.tCl + c.tBurst));
        EXPECT_EQ(m.stats().rowMisses, 1u);
        EXPECT_EQ(m.stats().bankConflicts, 0u);
    }
    {
        DramModel m(c); // immediately: PRE waits for tRAS after the first ACT
        const auto done = drive(m, {req(1, at(m, 4, 1), 0), req(2, at(m, 4, 2), 0)});
        EXPECT_EQ(done[1].finishPs, clocks(c, c.tRas + c.tRp + c.tRcd + c.tCl + c.tBurst));
        EXPECT_EQ(m.stats().bankConflicts, 1u);
    }
}

TEST(DramModel, OneBankDifferentRowsSerialise)
{
    DramConfig shortRas = oneChannel(); // tRAS shorter than ACT -> RD -> end of burst: RD -> PRE decides
    shortRas.tRas = shortRas.tRcd;
    for (const DramConfig& c : {oneChannel(), shortRas}) {
        const uint64_t n = 16;
        DramModel m(c);
        std::vector<DramRequest> reqs;
        for (uint64_t i = 0; i < n; ++i) reqs.push_back(req(i, at(m, 0, i), 0));
        const auto done = drive(m, reqs);
        // Each row costs a full row cycle: ACT, then PRE after tRAS and after RD + tBurst, then tRP.
        const uint64_t cycle = std::max<uint64_t>(c.tRas, c.tRcd + c.tBurst) + c.tRp;
        EXPECT_EQ(lastFinish(done), clocks(c, (n - 1) * cycle + idleClocks(c)));
        EXPECT_GE(lastFinish(done), clocks(c, n * (c.tRp + c.tRcd)));
        for (uint64_t i = 1; i < n; ++i) EXPECT_EQ(done[i].finishPs - done[i - 1].finishPs, clocks(c, cycle));
        EXPECT_EQ(m.stats().rowMisses, n - 1);
        EXPECT_EQ(m.stats().bankConflicts, n - 1);
    }
}

TEST(DramModel, CommandBusIssuesOneCommandPerClock)
{
    DramConfig c = oneChannel(); // one-clock bursts: ACT + RD per burst makes the command bus the limit
    c.banks = 16;
    c.tRcd = 2;
    c.tRas = 2;
    c.tBurst = 1;
    DramModel m(c);
    std::vector<DramRequest> reqs;
    const uint64_t n = c.banks;
    for (uint32_t b = 0; b < n; ++b) reqs.push_back(req(b, at(m, b, 0), 0));
    const auto done = drive(m, reqs);
    EXPECT_EQ(lastFinish(done), clocks(c, 2 * n - 1 + c.tCl + c.tBurst));
}

TEST(DramModel, DifferentBanksOverlap)
{
    const DramConfig c = oneChannel();
    ASSERT_LE(c.banks, c.tRcd); // every ACT issues before the first RD needs the command bus
    DramModel m(c);
    std::vector<DramRequest> reqs;
    for (uint32_t b = 0; b < c.banks; ++b) reqs.push_back(req(b, at(m, b, 7 * b + 1), 0));
    const auto done = drive(m, reqs);
    EXPECT_EQ(lastFinish(done), clocks(c, c.tRcd + c.tCl + uint64_t(c.banks) * c.tBurst));
    EXPECT_LT(lastFinish(done) * 3, clocks(c, c.banks * idleClocks(c)));
    EXPECT_EQ(m.stats().bankConflicts, 0u);
}

TEST(DramModel, SaturatedChannelApproachesButNeverExceedsPeak)
{
    const DramConfig c = oneChannel();
    DramModel m(c);
    std::vector<DramRequest> reqs;
    const uint64_t n = 4096;
    for (uint64_t i = 0; i < n; ++i) reqs.push_back(req(i, i * c.burstBytes, 0));
    const auto done = drive(m, reqs);
    const DramStats s = m.stats();
    const double seconds = double(lastFinish(done)) * 1e-12;
    const double bw = double(s.bytes) / seconds;
    EXPECT_EQ(s.bytes, n * c.burstBytes);
    EXPECT_LE(bw, m.peakBytesPerSecond());
    EXPECT_GT(bw, 0.9 * m.peakBytesPerSecond());
    EXPECT_LE(s.dataBusBusyPs, lastFinish(done));
    EXPECT_GT(s.rowHits, s.rowMisses + s.rowEmpties);

    // Random traffic on a many-channel device stays under peak too.
    const DramConfig g = DramConfig::preset("gddr6");
    DramModel mg(g);
    std::mt19937_64 rng(7);
    std::vector<DramRequest> rnd;
    for (uint64_t i = 0; i < 4000; ++i) rnd.push_back(req(i, (rng() % (1u << 28)) & ~uint64_t(31), 0, 64));
    const auto dg = drive(mg, rnd);
    EXPECT_LE(double(mg.stats().bytes) / (double(lastFinish(dg)) * 1e-12), mg.peakBytesPerSecond());
}

namespace {

// A(row 0) opens bank 0; later B (row 1, older) and C (row 0, younger) arrive together.
std::vector<DramCompletion> hitBehindMiss(DramScheduler sched, DramConfig& c, uint64_t& t)
{
    c = oneChannel();
    c.scheduler = sched;
    DramModel m(c);
    t = clocks(c, 200);
    return drive(m, {req(1, at(m, 0, 0, 0), 0), req(2, at(m, 0, 1, 0), t), req(3, at(m, 0, 0, 1), t)});
}

} // namespace

TEST(DramModel, FrFcfsServesYoungerRowHitFirst)
{
    DramConfig c;
    uint64_t t = 0;
    const auto done = hitBehindMiss(DramScheduler::FrFcfs, c, t);
    EXPECT_EQ(done[2].finishPs, t + clocks(c, c.tCl + c.tBurst));
    EXPECT_EQ(done[1].finishPs, t + clocks(c, c.tBurst + c.tRp + c.tRcd + c.tCl + c.tBurst));
    EXPECT_LT(done[2].finishPs, done[1].finishPs);
}

TEST(DramModel, FcfsKeepsArrivalOrder)
{
    DramConfig c;
    uint64_t t = 0;
    const auto done = hitBehindMiss(DramScheduler::Fcfs, c, t);
    EXPECT_EQ(done[1].finishPs, t + clocks(c, c.tRp + c.tRcd + c.tCl + c.tBurst));
    EXPECT_GT(done[2].finishPs, done[1].finishPs);
}

namespace {

// With bank 0 open on row 0, B (an ACT to idle bank 1, older) and C (a row hit, younger)
// arrive together: both commands are ready at the same edge.
std::vector<DramCompletion> readBesideActivate(DramScheduler sched, DramConfig& c, uint64_t& t)
{
    c = oneChannel();
    c.scheduler = sched;
    DramModel m(c);
    t = clocks(c, 200);
    return drive(m, {req(1, at(m, 0, 0, 0), 0), req(2, at(m, 1, 0, 0), t), req(3, at(m, 0, 0, 1), t)});
}

} // namespace

TEST(DramModel, FrFcfsGrantsTheReadFirst)
{
    DramConfig c;
    uint64_t t = 0;
    const auto done = readBesideActivate(DramScheduler::FrFcfs, c, t);
    EXPECT_EQ(done[2].finishPs, t + clocks(c, c.tCl + c.tBurst));
    EXPECT_EQ(done[1].finishPs, t + clocks(c, 1 + idleClocks(c)));
}

TEST(DramModel, FcfsGrantsTheOldestCommandFirst)
{
    DramConfig c;
    uint64_t t = 0;
    const auto done = readBesideActivate(DramScheduler::Fcfs, c, t);
    EXPECT_EQ(done[1].finishPs, t + clocks(c, idleClocks(c)));
    EXPECT_EQ(done[2].finishPs, t + clocks(c, 1 + c.tCl + c.tBurst));
}

TEST(DramModel, ClosedPageMakesEveryAccessARowEmpty)
{
    DramConfig c = oneChannel();
    c.pagePolicy = DramPagePolicy::Closed;
    const uint64_t gap = clocks(c, c.tRas + c.tRp + idleClocks(c));
    DramModel m(c);
    std::vector<DramRequest> reqs;
    for (uint64_t i = 0; i < 10; ++i) reqs.push_back(req(i, at(m, 1, 3, uint32_t(i)), i * gap)); // same row
    for (const DramCompletion& d : drive(m, reqs)) EXPECT_EQ(d.finishPs - d.arrivalPs, clocks(c, idleClocks(c)));
    EXPECT_EQ(m.stats().rowHits, 0u);
    EXPECT_EQ(m.stats().rowMisses, 0u);
    EXPECT_EQ(m.stats().rowEmpties, 10u);

    DramModel b2b(c); // back to back the auto-precharge waits for tRAS
    const auto done = drive(b2b, {req(1, at(b2b, 1, 3, 0), 0), req(2, at(b2b, 1, 3, 1), 0)});
    EXPECT_EQ(done[1].finishPs, clocks(c, c.tRas + c.tRp + idleClocks(c)));

    DramConfig one = c; // a multi-burst request in one row is one access
    one.banks = 1;
    DramModel mb(one);
    const auto d1 = drive(mb, {req(1, 0, 0, 4 * one.burstBytes)});
    EXPECT_EQ(d1[0].finishPs, clocks(one, idleClocks(one) + 3 * one.tBurst));
    EXPECT_EQ(mb.stats().rowEmpties, 1u);
    EXPECT_EQ(mb.stats().rowHits, 3u);
}

TEST(DramModel, RequestSpanningChannelsCompletesWithItsLastPiece)
{
    DramConfig c = DramConfig::preset("gddr3");
    c.refresh = false;
    DramModel m(c);
    // Two bursts in two channels proceed in parallel; four bursts over two bank rows of one channel do not.
    auto done = drive(m, {req(1, 0, 0, 2 * c.burstBytes)});
    EXPECT_EQ(done[0].finishPs, clocks(c, idleClocks(c)));
    DramModel m2(c);
    done = drive(m2, {req(1, 0, 0, 2 * c.channels * c.burstBytes)});
    EXPECT_EQ(done[0].finishPs, clocks(c, idleClocks(c) + c.tBurst));
    EXPECT_EQ(m2.stats().reads, 1u);
    EXPECT_EQ(m2.stats().bursts, 2u * c.channels);

    DramChannel ch(c, 0);
    EXPECT_THROW(ch.enqueue(req(1, 0, 0, 2 * c.burstBytes)), std::logic_error);
}

TEST(DramModel, QueueDepthBoundsAcceptance)
{
    DramConfig c = oneChannel();
    c.queueDepth = 4;
    DramModel m(c);
    for (uint64_t i = 0; i < 4; ++i) {
        EXPECT_TRUE(m.canAccept(at(m, 0, i)));
        m.enqueue(req(i, at(m, 0, i), 0));
    }
    EXPECT_FALSE(m.canAccept(0));
    EXPECT_THROW(m.enqueue(req(9, 0, 0)), std::logic_error);
    std::vector<DramCompletion> done;
    m.advanceTo(clocks(c, c.tRcd), done); // the first RD leaves the queue
    EXPECT_TRUE(m.canAccept(0));
}

TEST(DramModel, RefreshBlocksTheChannelForTrfc)
{
    DramConfig c = oneChannel();
    c.refresh = true;
    DramModel m(c);
    const uint64_t due = clocks(c, c.tRefi);
    const auto done = drive(m, {req(1, 0, due)});
    EXPECT_EQ(done[0].finishPs, due + clocks(c, c.tRfc + idleClocks(c)));
    EXPECT_EQ(m.stats().refreshes, 1u);
    EXPECT_EQ(m.nextEventPs(), kNeverPs); // idle: refresh alone asks for no wake-up
    std::vector<DramCompletion> none;
    m.advanceTo(due + 10 * clocks(c, c.tRefi), none); // ... and catches up on the next advance
    EXPECT_EQ(m.stats().refreshes, 11u);
    EXPECT_TRUE(none.empty());

    DramReservation lt(c, true);
    EXPECT_EQ(lt.reserve(0, 32, due), done[0].finishPs);
}

// The shortest refresh interval the config allows still lets every request through:
// an ACT issued just before a refresh falls due is closed by it, and the next window
// must leave room to open and read the row (DramConfig::refreshFloor). At t_refi = 200
// on the default device AT opened and closed one row forever. Each arrival phase
// around the refresh, at the floor + 1 to 40 clocks, in both page policies.
TEST(DramModel, EveryRequestGetsThroughBetweenTightRefreshes)
{
    for (const DramPagePolicy policy : {DramPagePolicy::Open, DramPagePolicy::Closed}) {
        for (uint32_t extra = 1; extra <= 40; ++extra) {
            DramConfig c; // the default device: tRFC 160, tRAS 28, tRP 12, tRCD 12
            c.channels = 1;
            c.refresh = true;
            c.pagePolicy = policy;
            c.tRefi = uint32_t(c.refreshFloor()) + extra;
            ASSERT_NO_THROW(c.validate());
            for (uint64_t phase = 0; phase < 60; ++phase) {
                DramModel m(c);
                const uint64_t arrive = clocks(c, c.tRefi - 40 + phase);
                m.enqueue(req(1, at(m, 0, 3), arrive));
                std::vector<DramCompletion> done;
                uint64_t now = arrive;
                // Bounded: a livelock would run forever.
                for (int steps = 0; done.empty() && steps < 1000; ++steps) {
                    const uint64_t next = m.nextEventPs();
                    ASSERT_NE(next, kNeverPs);
                    now = std::max(now, next);
                    m.advanceTo(now, done);
                }
                ASSERT_EQ(done.size(), 1u) << "t_refi " << c.tRefi << ", arrival " << arrive << " ps";
                EXPECT_LE(done[0].finishPs, arrive + clocks(c, 2 * c.tRefi))
                    << "t_refi " << c.tRefi << ", arrival " << arrive << " ps";
            }
        }
    }
    DramConfig tight;
    tight.refresh = true;
    tight.tRefi = uint32_t(tight.refreshFloor()); // 212: one clock too few
    EXPECT_THROW(tight.validate(), InputError);
}

TEST(DramModel, FixedModelIsLatencyPlusSerialisation)
{
    DramConfig c = oneChannel();
    c.model = DramModelKind::Fixed;
    c.fixedLatencyPs = 50000;
    c.fixedBytesPerSecond = 32000000000ull; // 64 B in 2000 ps
    DramModel m(c);
    auto done = drive(m, {req(1, 0, 1234, 64)});
    EXPECT_EQ(done[0].finishPs, 1234u + 50000u + 2000u);

    DramModel b(c);
    std::vector<DramRequest> reqs;
    for (uint64_t i = 0; i < 8; ++i) reqs.push_back(req(i, i * 64, 0, 64));
    done = drive(b, reqs);
    for (uint64_t i = 0; i < 8; ++i) EXPECT_EQ(done[i].finishPs, (i + 1) * 2000 + 50000);
    EXPECT_EQ(b.stats().dataBusBusyPs, 8u * 2000u);

    // The loosely-timed pipe books the same times; without contention each sees it idle.
    DramReservation lt(c, true), free(c, false);
    for (uint64_t i = 0; i < 8; ++i) {
        EXPECT_EQ(lt.reserve(i * 64, 64, 0), done[i].finishPs);
        EXPECT_EQ(free.reserve(i * 64, 64, 0), 52000u);
    }
}

TEST(DramReservation, IdleLatencyEqualsBankedModel)
{
    DramConfig c = DramConfig::preset("ddr4");
    c.refresh = false;
    std::mt19937_64 rng(3);
    for (int i = 0; i < 50; ++i) {
        const uint64_t addr = rng() % (1u << 30);
        const uint32_t bytes = uint32_t(1 + rng() % 512);
        DramModel m(c);
        DramReservation lt(c, true), free(c, false);
        const uint64_t now = clocks(c, rng() % 1000);
        const uint64_t expect = drive(m, {req(1, addr, now, bytes)})[0].finishPs;
        EXPECT_EQ(lt.reserve(addr, bytes, now), expect);
        EXPECT_EQ(free.reserve(addr, bytes, now), expect);
    }
    // A sparse stream sees the same row hits and misses in both models.
    DramModel m(c);
    DramReservation lt(c, true);
    std::vector<DramRequest> reqs;
    for (uint64_t i = 0; i < 200; ++i)
        reqs.push_back(req(i, (rng() % (1u << 20)) & ~uint64_t(63), i * clocks(c, 500), 64));
    const auto done = drive(m, reqs);
    for (uint64_t i = 0; i < 200; ++i) EXPECT_EQ(lt.reserve(reqs[i].addr, 64, reqs[i].arrivalPs), done[i].finishPs);
    EXPECT_EQ(lt.stats().rowHits, m.stats().rowHits);
    EXPECT_GT(lt.stats().rowHits, 0u);
}

// Both page policies and refresh: a sparse stream (every request finds the DRAM
// idle) costs the same in the loosely-timed calendar as in the banked model, request
// for request, with the same row hits, misses and empties.
TEST(DramReservation, SparseStreamMatchesBankedModelUnderEveryPagePolicy)
{
    for (const char* preset : {"gddr3", "ddr4"})
        for (DramPagePolicy page : {DramPagePolicy::Open, DramPagePolicy::Closed}) {
            DramConfig c = DramConfig::preset(preset);
            c.refresh = false;
            c.pagePolicy = page;
            DramModel m(c);
            DramReservation lt(c, true);
            std::mt19937_64 rng(29);
            std::vector<DramRequest> reqs;
            for (uint64_t i = 0; i < 300; ++i)
                reqs.push_back(
                    req(i, (rng() % (1u << 18)) & ~uint64_t(31), i * clocks(c, 400), uint32_t(32 + rng() % 97)));
            const auto done = drive(m, reqs);
            for (uint64_t i = 0; i < reqs.size(); ++i) {
                // LT has no command bus: a request of several bursts may get its ACTs
                // and RDs a clock earlier each than the banked model's one command per
                // clock allows; one burst is exact.
                const uint64_t bursts = m.decoder().burstCount(reqs[i].addr, reqs[i].bytes);
                const uint64_t got = lt.reserve(reqs[i].addr, reqs[i].bytes, reqs[i].arrivalPs);
                const uint64_t want = done[i].finishPs;
                const std::string what = std::string(preset) + (page == DramPagePolicy::Open ? " open" : " closed") +
                                         " request " + std::to_string(i);
                if (bursts == 1) {
                    ASSERT_EQ(got, want) << what;
                } else {
                    ASSERT_LE(got, want) << what;
                    ASSERT_LE(want - got, 2 * bursts * ck(c)) << what;
                }
            }
            EXPECT_EQ(lt.stats().rowHits, m.stats().rowHits);
            EXPECT_EQ(lt.stats().rowMisses, m.stats().rowMisses);
            EXPECT_EQ(lt.stats().rowEmpties, m.stats().rowEmpties);
            if (page == DramPagePolicy::Closed) {
                EXPECT_EQ(lt.stats().rowMisses, 0u) << "closed page never finds a row open";
            }
        }
}

// Back-pressure, as the banked model's bounded controller queue applies it: with room
// for two requests, a third arriving with them enters only when one has had its last
// burst read, so it finishes an idle latency after that; with room for three it runs
// alongside (other banks).
TEST(DramReservation, AFullControllerQueueHoldsRequestsBack)
{
    DramConfig c = oneChannel();
    DramModel m(c);
    const uint64_t idle = clocks(c, idleClocks(c));
    for (uint32_t depth : {2u, 3u}) {
        c.queueDepth = depth;
        DramReservation lt(c, true);
        std::vector<uint64_t> f;
        for (uint32_t b = 0; b < 3; ++b) f.push_back(lt.reserve(at(m, b, 1), 32, 0));
        EXPECT_EQ(f[0], idle);
        if (depth == 3) {
            EXPECT_LT(f[2], 2 * idle) << "room for all three: they overlap";
        } else {
            const uint64_t firstRd = f[0] - clocks(c, c.tCl + c.tBurst);
            EXPECT_GE(f[2], firstRd + idle) << "the third waits for a queue slot";
        }
    }
}

// Requests held back by a full queue enter it one per request that leaves, in
// order, as from AT's FIFO backlog: with room for two, eight requests arriving
// together (eight banks, one channel) enter as each earlier one has its last burst
// read, so each RD is at least tRCD after the RD of the request two before it. (The
// rule used to look only at the requests in the queue at an arrival, so every
// request held back at once entered at the first exit: the queue held up to seven,
// and a paper-2009 LT run was 18 % fast for GrUG.) AT's banked model is the
// reference: the same finish times within one command-bus clock per request.
TEST(DramReservation, HeldBackRequestsEnterOneExitEachInOrder)
{
    DramConfig c = oneChannel();
    c.queueDepth = 2;
    DramModel m(c);
    DramReservation lt(c, true);
    std::vector<DramRequest> reqs;
    std::vector<uint64_t> f;
    for (uint32_t b = 0; b < 8; ++b) {
        reqs.push_back(req(b, at(m, b, 1), 0));
        f.push_back(lt.reserve(at(m, b, 1), 32, 0));
    }
    for (size_t k = 2; k < f.size(); ++k)
        EXPECT_GE(f[k], f[k - 2] + clocks(c, c.tRcd))
            << "request " << k << " entered before request " << k - 2 << " left";
    const std::vector<DramCompletion> done = drive(m, reqs);
    for (size_t k = 0; k < f.size(); ++k) {
        EXPECT_GE(done[k].finishPs + clocks(c, k + 1), f[k]) << "request " << k;
        EXPECT_LE(done[k].finishPs, f[k] + clocks(c, k + 1)) << "request " << k;
    }
}

// The LT controller queue's admission against a scan of every booked request: the
// first tau >= t, among t and the exits after it, at which fewer than `depth`
// requests have entered and not left. Requests enter where admission says (held
// back in line when it is full) and are asked about and booked in any time order
// within a window, with the queue pruned as the window moves on, as LT's cores do.
TEST(ControllerQueue, AdmissionAgreesWithAScanOfEveryRequest)
{
    struct Booked {
        uint64_t entry, exit;
    };
    for (uint32_t depth : {1u, 2u, 5u}) {
        for (uint64_t seed = 1; seed <= 8; ++seed) {
            std::mt19937_64 rng(seed * 977 + depth);
            auto next = [&rng](uint64_t n) { return rng() % n; };
            ControllerQueue q(depth);
            std::vector<Booked> all;
            auto held = [&all](uint64_t tau) {
                size_t n = 0;
                for (const Booked& b : all) n += b.entry <= tau && tau < b.exit;
                return n;
            };
            uint64_t floor = 0;
            for (int i = 0; i < 400; ++i) {
                const uint64_t t = floor + next(200);
                std::vector<uint64_t> candidates{t};
                for (const Booked& b : all)
                    if (b.exit > t) candidates.push_back(b.exit);
                std::sort(candidates.begin(), candidates.end());
                uint64_t want = 0;
                for (uint64_t tau : candidates)
                    if (held(tau) < depth) {
                        want = tau;
                        break;
                    }
                const uint64_t got = q.admission(t);
                ASSERT_EQ(got, want) << "depth " << depth << " seed " << seed << " request " << i << " at " << t;
                const uint64_t probe = floor + next(400);
                ASSERT_EQ(q.occupancy(probe), held(probe)) << "at " << probe;
                const uint64_t exit = got + 1 + next(60);
                q.add(got, exit);
                all.push_back({got, exit});
                if (i % 25 == 24) q.prune(floor += next(40));
            }
        }
    }
}

TEST(DramReservation, WithoutContentionLoadIsIgnored)
{
    DramConfig c = DramConfig::preset("gddr3");
    c.refresh = false;
    DramReservation free(c, false);
    for (uint64_t i = 0; i < 100; ++i)
        EXPECT_EQ(free.reserve((i % 3) * 4096 * 64, 32, 0), clocks(c, idleClocks(c))); // same banks, other rows
}

// More load, more latency on average (a single request may gain: a row another
// request opened can turn its miss into a hit, as under FR-FCFS).
TEST(DramReservation, MeanLatencyNeverFallsAsLoadRises)
{
    DramConfig c = DramConfig::preset("gddr3");
    c.refresh = false;
    std::mt19937_64 rng(11);
    std::vector<uint64_t> addrs;
    for (int i = 0; i < 300; ++i) addrs.push_back(rng() % (1u << 22));
    double prevMean = -1;
    for (uint64_t gap : {64, 32, 16, 8, 4, 2, 1, 0}) { // clocks between requests
        DramReservation lt(c, true);
        double sum = 0;
        for (size_t i = 0; i < addrs.size(); ++i) {
            const uint64_t now = clocks(c, i * gap);
            const uint64_t lat = lt.reserve(addrs[i], 32, now) - now;
            EXPECT_GE(lat, clocks(c, idleClocks(c)) - clocks(c, c.tRcd)) << "never faster than a row hit";
            sum += double(lat);
        }
        EXPECT_GE(sum / double(addrs.size()), prevMean) << "gap " << gap;
        prevMean = sum / double(addrs.size());
    }
    EXPECT_GT(prevMean, double(clocks(c, idleClocks(c))) * 2);
}

// Loosely-timed cores book out of time order. A request booked after a later one
// must not queue behind it: on another bank it sees an idle channel, and on the same
// bank it takes the gap before the later booking when that gap is long enough.
TEST(DramReservation, EarlierRequestsBookedLaterFillTheGaps)
{
    const DramConfig c = oneChannel();
    DramModel m(c); // for the decoder
    const uint64_t idle = clocks(c, idleClocks(c));
    const uint64_t late = clocks(c, 1000);
    DramReservation lt(c, true);
    EXPECT_EQ(lt.reserve(at(m, 0, 1), 32, late), late + idle);
    EXPECT_EQ(lt.reserve(at(m, 1, 1), 32, 0), idle) << "other bank, earlier: no head-of-line blocking";
    EXPECT_EQ(lt.reserve(at(m, 0, 2), 32, clocks(c, 10)), clocks(c, 10) + idle) << "same bank, long gap before";
    // Too close before the later booking to fit ACT..PRE..tRP: it goes after it
    // (a miss behind row 1), and the later booking keeps its time.
    const uint64_t close = late - clocks(c, 2);
    EXPECT_GT(lt.reserve(at(m, 0, 3), 32, close), late + idle);
    EXPECT_EQ(lt.stats().reads, 4u);
}

// FR-FCFS serves a row hit before an older miss to another row: a burst that arrives
// while its row is open is a hit even when a later request to another row of the
// bank was booked first.
TEST(DramReservation, RowHitWhileTheRowIsOpenEvenIfBookedLate)
{
    const DramConfig c = oneChannel();
    DramModel m(c);
    DramReservation lt(c, true);
    const uint64_t t0 = 0, tMiss = clocks(c, 3), tHit = clocks(c, 2);
    lt.reserve(at(m, 0, 1, 0), 32, t0);
    lt.reserve(at(m, 0, 2, 0), 32, tMiss);
    const uint64_t hit = lt.reserve(at(m, 0, 1, 1), 32, tHit);
    EXPECT_EQ(lt.stats().rowHits, 1u);
    EXPECT_LE(hit, clocks(c, idleClocks(c) + c.tBurst)) << "right behind the first read";
}

// Random bookings in random order (cores a quantum apart): every completion is at
// least an unloaded row hit after its arrival, and no two bursts of a channel share
// the data bus.
TEST(DramReservation, OutOfOrderBookingsNeverOverlapOnTheDataBus)
{
    DramConfig c = DramConfig::preset("gddr6");
    c.channels = 2;
    DramModel m(c);
    std::mt19937_64 rng(17);
    for (int round = 0; round < 4; ++round) {
        DramReservation lt(c, true);
        std::map<uint32_t, std::vector<uint64_t>> finishes;
        for (int i = 0; i < 2000; ++i) {
            const uint64_t now = clocks(c, uint64_t(i) * 2 + rng() % 400); // up to 400 clocks out of order
            const uint64_t addr = at(m, uint32_t(rng() % c.banks), rng() % 4, uint32_t(rng() % 8), uint32_t(rng() % 2));
            const uint64_t f = lt.reserve(addr, 32, now);
            EXPECT_GE(f, now + clocks(c, c.tCl + c.tBurst));
            finishes[m.decoder().decode(addr).channel].push_back(f);
            if (i % 100 == 99) lt.prune(clocks(c, uint64_t(i) * 2)); // the kernel's time moves on
        }
        for (auto& [ch, f] : finishes) {
            std::sort(f.begin(), f.end());
            for (size_t i = 1; i < f.size(); ++i) ASSERT_GE(f[i] - f[i - 1], clocks(c, c.tBurst)) << "channel " << ch;
        }
        EXPECT_GT(lt.stats().rowHits, 0u);
        EXPECT_GT(lt.stats().refreshes, 0u) << "gddr6 refreshes";
    }
}

TEST(DramModel, SameStreamSameCompletions)
{
    const DramConfig c = DramConfig::preset("gddr6"); // refresh on
    auto stream = [&] {
        std::mt19937_64 rng(5);
        std::vector<DramRequest> reqs;
        for (uint64_t i = 0; i < 3000; ++i)
            reqs.push_back(req(i, rng() % (1u << 24), (i / 4) * 3000, uint32_t(16 + rng() % 100)));
        return reqs;
    };
    DramModel a(c), b(c), sliced(c);
    const auto da = drive(a, stream());
    const auto db = drive(b, stream());
    const auto ds = drive(sliced, stream(), 777);
    ASSERT_EQ(da.size(), db.size());
    for (size_t i = 0; i < da.size(); ++i) {
        EXPECT_EQ(da[i].finishPs, db[i].finishPs);
        EXPECT_EQ(da[i].finishPs, ds[i].finishPs);
    }
    EXPECT_GT(a.stats().refreshes, 0u);
    EXPECT_EQ(a.stats().totalLatencyPs, sliced.stats().totalLatencyPs);
}

TEST(AddressDecoder, BijectiveAndChannelsInterleaveFirst)
{
    for (const char* name : {"gddr3", "gddr6", "ddr4"}) {
        const DramConfig c = DramConfig::preset(name);
        const AddressDecoder d(c);
        std::vector<std::tuple<uint32_t, uint32_t, uint64_t, uint32_t>> seen;
        const uint64_t n = uint64_t(1) << 16;
        uint64_t wrong = 0;
        for (uint64_t i = 0; i < n; ++i) {
            const uint64_t addr = i * c.burstBytes;
            const DramAddress a = d.decode(addr + (i % c.burstBytes)); // any byte of the burst
            wrong += d.encode(a) != addr || a.channel != i % c.channels || a.bank != (i / c.channels) % c.banks;
            seen.emplace_back(a.channel, a.bank, a.row, a.column);
        }
        EXPECT_EQ(wrong, 0u) << name;
        std::sort(seen.begin(), seen.end());
        EXPECT_EQ(std::unique(seen.begin(), seen.end()), seen.end()) << name;
        // One row of every bank of every channel, then the next row.
        const uint64_t rowSpan = uint64_t(c.channels) * c.banks * c.rowBytes;
        EXPECT_EQ(d.decode(rowSpan - 1).row, 0u);
        EXPECT_EQ(d.decode(rowSpan).row, 1u);
    }
}

TEST(DramConfig, PresetsHaveTheirPeakBandwidth)
{
    for (const char* name : {"gddr3", "gddr6", "ddr4"}) {
        const DramConfig c = DramConfig::preset(name);
        EXPECT_NO_THROW(c.validate());
        EXPECT_DOUBLE_EQ(c.peakBytesPerSecond(),
                         double(c.channels) * c.burstBytes * 1e12 / (double(c.tBurst) * double(c.clockPs())));
    }
    EXPECT_DOUBLE_EQ(DramConfig::preset("ddr4").peakBytesPerSecond(), 51.2e9);     // 625 ps exactly
    EXPECT_NEAR(DramConfig::preset("gddr3").peakBytesPerSecond(), 140.8e9, 0.1e9); // GTX 280 class
    EXPECT_NEAR(DramConfig::preset("gddr6").peakBytesPerSecond(), 448e9, 1e9);
    EXPECT_THROW(DramConfig::preset("hbm9"), InputError);
}

TEST(DramConfig, NonsenseIsAnInputError)
{
    const auto rejects = [](auto mutate, const char* key) {
        DramConfig c = DramConfig::preset("gddr3");
        mutate(c);
        try {
            c.validate();
            ADD_FAILURE() << key << " accepted";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
        }
    };
    rejects([](DramConfig& c) { c.banks = 0; }, "dram.banks");
    rejects([](DramConfig& c) { c.banks = 6; }, "dram.banks");
    rejects([](DramConfig& c) { c.channels = 3; }, "dram.channels");
    rejects([](DramConfig& c) { c.burstBytes = 0; }, "dram.burst_bytes");
    rejects([](DramConfig& c) { c.rowBytes = 16; }, "dram.row_bytes");
    rejects([](DramConfig& c) { c.clockMHz = 0; }, "dram.clock_mhz");
    rejects([](DramConfig& c) { c.tBurst = 0; }, "dram.t_burst");
    rejects([](DramConfig& c) { c.tRas = 1; }, "dram.t_ras");
    rejects([](DramConfig& c) { c.queueDepth = 0; }, "dram.queue_depth");
    rejects([](DramConfig& c) { c.tRefi = c.tRfc; }, "dram.t_refi");
    rejects([](DramConfig& c) { c.model = DramModelKind::Fixed, c.fixedBytesPerSecond = 0; }, "dram.fixed_gbps");
    DramConfig bad = DramConfig::preset("gddr3");
    bad.banks = 3;
    EXPECT_THROW(DramModel{bad}, InputError);
    EXPECT_THROW((DramReservation{bad, true}), InputError);
}

namespace {
// Runs a DramFrontEnd on requests all pushed at once (in the order given), as the
// replay does; returns each request's finish time by id.
std::map<uint64_t, uint64_t> frontEnd(const DramConfig& c, const std::vector<DramRequest>& reqs,
                                      std::vector<DramBacklogStats>* backlog = nullptr)
{
    DramFrontEnd fe(c);
    for (const DramRequest& r : reqs) fe.push(r);
    std::map<uint64_t, uint64_t> finish;
    std::vector<DramCompletion> done;
    uint64_t now = 0;
    for (;;) {
        done.clear();
        fe.step(now, done);
        for (const DramCompletion& d : done) finish[d.id] = d.finishPs;
        const uint64_t next = fe.nextEventPs(now);
        if (next == kNeverPs) break;
        now = next;
    }
    if (backlog) *backlog = fe.backlogStats();
    return finish;
}
} // namespace

// Head of line: with one shared backlog a request for an idle channel waits behind one
// for a full channel; per channel it enters at once, and a request spanning both
// channels completes when its waiting piece has been read.
TEST(DramFrontEnd, PerChannelBacklogHasNoHeadOfLineBlocking)
{
    DramConfig c = DramConfig::preset("gddr3");
    c.refresh = false;
    c.channels = 2;
    c.queueDepth = 1;
    DramModel m(c);
    const uint64_t a0 = at(m, 0, 0, 0, 0), b0 = at(m, 1, 0, 0, 0), a1 = at(m, 0, 0, 0, 1);
    // A fills channel 0; B waits for it; C is for idle channel 1.
    const std::vector<DramRequest> reqs = {req(1, a0, 0), req(2, b0, 0), req(3, a1, 0)};
    c.backlog = DramBacklog::Shared;
    std::vector<DramBacklogStats> bl;
    auto shared = frontEnd(c, reqs, &bl);
    // B enters when A's RD leaves the queue (tRCD), C right behind it; B's ACT takes
    // the next command-bus clock after that RD.
    EXPECT_EQ(shared[1], clocks(c, idleClocks(c)));
    EXPECT_EQ(shared[2], clocks(c, c.tRcd + 1 + idleClocks(c)));
    EXPECT_EQ(shared[3], clocks(c, c.tRcd + idleClocks(c)));
    EXPECT_EQ(bl[1].waited, 1u);
    EXPECT_EQ(bl[1].totalWaitPs, clocks(c, c.tRcd));
    c.backlog = DramBacklog::PerChannel;
    auto per = frontEnd(c, reqs, &bl);
    EXPECT_EQ(per[1], shared[1]);
    EXPECT_EQ(per[2], shared[2]);
    EXPECT_EQ(per[3], clocks(c, idleClocks(c))); // no wait behind channel 0
    EXPECT_EQ(bl[1].waited, 0u);
    EXPECT_EQ(bl[0].waited, 1u);

    // A two-channel request behind A: its channel-1 piece enters at once, its
    // channel-0 piece after A's RD; it completes with that piece.
    const std::vector<DramRequest> span = {req(1, a0, 0), req(2, at(m, 1, 0, 0, 0), 0, 2 * c.burstBytes)};
    auto s = frontEnd(c, span, &bl);
    EXPECT_EQ(bl[1].waited, 0u);
    EXPECT_EQ(bl[0].waited, 1u);
    EXPECT_EQ(s[2], clocks(c, c.tRcd + 1 + idleClocks(c)));
}
