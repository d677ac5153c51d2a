// The DDR4/GDDR5 rules between banks, closed form: bank groups with tCCD_S/L and
// tRRD_S/L, the four-activate window, tRTP, in the timing checker (AT), the banked
// model end to end and the loosely-timed calendar; and the mapping-string address
// split. Every rule is off by default (the presets' numbers do not move).
#include <algorithm>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "AddressDecoder.h"
#include "BankState.h"
#include "DramReservation.h"
#include "DramTestUtil.h"
#include "TimingChecker.h"
#include "geometry/Error.h"

using namespace grug;
using namespace grug::dramtest;

namespace {

// One channel, 8 banks in two groups (0-3, 4-7), every rule on.
DramConfig grouped()
{
    DramConfig c = oneChannel();
    c.bankGroups = 2;
    c.tRrdS = 3, c.tRrdL = 5, c.tFaw = 20;
    c.tCcdS = 5, c.tCcdL = 7, c.tRtp = 6;
    return c;
}

// Five reads to banks 0-4, other rows, all at time 0: five activates back to back.
std::vector<DramRequest> fiveActivates(const DramModel& m)
{
    std::vector<DramRequest> r;
    for (uint32_t b = 0; b < 5; ++b) r.push_back(req(b, at(m, b, 10 + b), 0));
    return r;
}

// One burst per request, tRRD_S = 2, tFAW = 40, tBurst = 1: the reads never wait
// for the data or command bus, so only the activates' spacing shows.
DramConfig fawDevice(uint32_t faw)
{
    DramConfig c = oneChannel();
    c.tBurst = 1;
    c.burstBytes = 32;
    c.tRrdS = 2;
    c.tFaw = faw;
    return c;
}

} // namespace

TEST(DramRules, ActivateSpacingDependsOnTheBankGroup)
{
    const DramConfig c = grouped();
    TimingChecker ck(c, false);
    ck.insert(DramCommand::Act, 0, 0, 1);
    EXPECT_EQ(ck.earliest(DramCommand::Act, 4, 0), clocks(c, 3)); // other group: tRRD_S
    EXPECT_EQ(ck.earliest(DramCommand::Act, 1, 0), clocks(c, 5)); // same group: tRRD_L
}

TEST(DramRules, TheFifthActivateWaitsForTheFourActivateWindow)
{
    const DramConfig c = grouped();
    TimingChecker ck(c, false);
    // ACTs at 0 (group 0), 3 (group 1), 6 (group 0: 0 + tRRD_L = 5, 3 + tRRD_S = 6), 9.
    const uint32_t banks[] = {0, 4, 1, 5};
    for (uint32_t b : banks) ck.insert(DramCommand::Act, b, ck.earliest(DramCommand::Act, b, 0), 1);
    EXPECT_EQ(ck.bank(5).nextRd(), clocks(c, 9 + c.tRcd));
    // The fifth: tRRD alone allows max(6 + 5, 9 + 3) = 12; the window from 0 says 20.
    EXPECT_EQ(ck.earliest(DramCommand::Act, 2, 0), clocks(c, c.tFaw));
    DramConfig off = c;
    off.tFaw = 0;
    TimingChecker free(off, false);
    for (uint32_t b : banks) free.insert(DramCommand::Act, b, free.earliest(DramCommand::Act, b, 0), 1);
    EXPECT_EQ(free.earliest(DramCommand::Act, 2, 0), clocks(c, 12));
}

TEST(DramRules, ReadSpacingDependsOnTheBankGroup)
{
    const DramConfig c = grouped();
    TimingChecker ck(c, false);
    ck.insert(DramCommand::Act, 0, 0, 1);                             // reads from 12
    ck.insert(DramCommand::Act, 4, clocks(c, 3), 1);                  // from 15
    ck.insert(DramCommand::Act, 1, clocks(c, 6), 1);                  // from 18
    ck.insert(DramCommand::Rd, 0, clocks(c, c.tRcd));                 // RD at 12
    EXPECT_EQ(ck.earliest(DramCommand::Rd, 4, 0), clocks(c, 12 + 5)); // tCCD_S = 5 beats nextRd 15
    EXPECT_EQ(ck.earliest(DramCommand::Rd, 1, 0), clocks(c, 12 + 7)); // tCCD_L = 7 beats nextRd 18
}

TEST(DramRules, ReadToPrechargeKeepsTrtp)
{
    const DramConfig c = grouped();
    const DramTimingPs t = c.timing();
    BankState b;
    b.activate(0, 3, t);
    b.read(clocks(c, 30), false, t); // after tRAS (28): tRTP decides
    EXPECT_EQ(b.nextPre(), clocks(c, 30 + 6));
    DramConfig off = c;
    off.tRtp = 0;
    BankState o;
    o.activate(0, 3, off.timing());
    o.read(clocks(c, 30), false, off.timing());
    EXPECT_EQ(o.nextPre(), clocks(c, 30 + c.tBurst));
}

// Four activates within tFAW delay the fifth by exactly the remainder of the window:
// its ACT moves from 4 tRRD_S = 8 to tFAW = 40 clocks, in AT and in LT, in any
// booking order.
TEST(DramRules, FourActivatesWithinTfawDelayTheFifthByTheRemainder)
{
    const DramConfig c = fawDevice(40), off = fawDevice(0);
    const uint64_t read = c.tRcd + c.tCl + c.tBurst; // ACT -> last data beat
    DramModel m(c), mOff(off);
    const auto done = drive(m, fiveActivates(m));
    const auto doneOff = drive(mOff, fiveActivates(mOff));
    for (uint64_t i = 0; i < 4; ++i) EXPECT_EQ(done[i].finishPs, clocks(c, 2 * i + read));
    EXPECT_EQ(done[4].finishPs, clocks(c, 40 + read));
    EXPECT_EQ(doneOff[4].finishPs, clocks(c, 8 + read));
    EXPECT_EQ(done[4].finishPs - doneOff[4].finishPs, clocks(c, 40 - 4 * 2));

    std::vector<uint64_t> expect;
    for (const DramCompletion& d : done) expect.push_back(d.finishPs);
    for (bool reversed : {false, true}) {
        DramReservation lt(c, true);
        std::vector<DramRequest> r = fiveActivates(m);
        if (reversed) std::reverse(r.begin(), r.end());
        std::vector<uint64_t> got;
        for (const DramRequest& q : r) got.push_back(lt.reserve(q.addr, q.bytes, 0));
        std::sort(got.begin(), got.end());
        EXPECT_EQ(got, expect) << (reversed ? "reversed" : "in order");
    }
    // Booked after four later activates, an earlier request still keeps the window.
    DramReservation lt(c, true);
    for (uint32_t b = 0; b < 4; ++b) lt.reserve(at(m, b, 10 + b), 32, clocks(c, 2 * b));
    EXPECT_EQ(lt.reserve(at(m, 4, 14), 32, clocks(c, 1)), clocks(c, 40 + read));
}

// A single request of many bursts meets every rule on its own (tCCD_L between its
// bursts in one group, tRRD/tFAW between its activates). With the rules off the
// loosely-timed bookings (calendars, and an idle channel copy) cost exactly what the
// banked model schedules on an idle device. With them on the orders differ: AT's
// FR-FCFS issues ready reads first over a one-command-per-clock bus, LT books each
// burst's ACT and RD in turn, so a burst can land a few clocks either way (measured:
// within 9 clocks over 60 requests of up to 32 bursts). The bound is a clock per burst.
TEST(DramRules, IdleRequestsCostTheSameInLtAndAt)
{
    for (bool rules : {false, true}) {
        DramConfig c = DramConfig::preset("ddr4");
        c.refresh = false;
        if (rules) {
            c.bankGroups = 4;
            c.tCcdS = 4, c.tCcdL = 8, c.tRrdS = 4, c.tRrdL = 8, c.tFaw = 34, c.tRtp = 12;
        }
        std::mt19937_64 rng(11);
        uint64_t slips = 0;
        for (int i = 0; i < 60; ++i) {
            const uint64_t addr = rng() % (1u << 30);
            const uint32_t bytes = uint32_t(1 + rng() % 2048);
            DramModel m(c);
            DramReservation lt(c, true), free(c, false);
            const uint64_t now = clocks(c, rng() % 1000);
            const uint64_t at = drive(m, {req(1, addr, now, bytes)})[0].finishPs;
            const uint64_t booked = lt.reserve(addr, bytes, now);
            const uint64_t copy = free.reserve(addr, bytes, now);
            if (!rules) {
                EXPECT_EQ(copy, booked);
            } // contention off: an in-order idle copy
            const uint64_t bursts = m.decoder().burstCount(addr, bytes);
            const uint64_t diff = booked > at ? booked - at : at - booked;
            if (!rules) {
                EXPECT_EQ(booked, at) << addr << " " << bytes;
            }
            EXPECT_LE(diff, clocks(c, bursts)) << addr << " " << bytes;
            slips += diff != 0;
        }
        if (rules) {
            EXPECT_GT(slips, 0u);
        } // the bound is tested, not vacuous
    }
}

TEST(DramRules, RulesSlowAStreamDownOnlyWhenOn)
{
    DramConfig c = DramConfig::preset("ddr4");
    c.refresh = false;
    std::vector<DramRequest> reqs;
    std::mt19937_64 rng(5);
    for (uint64_t i = 0; i < 400; ++i)
        reqs.push_back(req(i, (rng() % (1u << 26)) & ~uint64_t(63), i * clocks(c, 3), 64));
    DramModel base(c);
    const uint64_t t0 = lastFinish(drive(base, reqs));
    c.bankGroups = 4;
    DramModel grouped0(c); // groups alone change nothing
    EXPECT_EQ(lastFinish(drive(grouped0, reqs)), t0);
    c.tCcdL = 8, c.tRrdS = 4, c.tRrdL = 8, c.tFaw = 34;
    DramModel ruled(c);
    EXPECT_GT(lastFinish(drive(ruled, reqs)), t0);
}

TEST(AddressMapping, DramsimDefaultSplitsFieldsFromTheTop)
{
    DramConfig c = DramConfig::preset("ddr4"); // 2 channels, 16 banks, 8 KiB rows, 64 B bursts
    c.bankGroups = 4;
    c.rows = 1 << 16;
    c.addressMapping = "chrobabgraco"; // ch(1) ro(16) ba(2) bg(2) ra(0) co(7) | offset(6)
    const AddressDecoder d(c);
    // From bit 6 up: co [6, 13), bg [13, 15), ba [15, 17), ro [17, 33), ch 33.
    const uint64_t addr = (uint64_t(1) << 33) | (uint64_t(0x1234) << 17) | (uint64_t(2) << 15) | (uint64_t(3) << 13) |
                          (uint64_t(77) << 6) | 5;
    const DramAddress a = d.decode(addr);
    EXPECT_EQ(a.channel, 1u);
    EXPECT_EQ(a.row, 0x1234u);
    EXPECT_EQ(a.bank, 3u * 4 + 2); // group 3, bank 2 in it
    EXPECT_EQ(a.column, 77u);
    EXPECT_EQ(d.encode(a), addr & ~uint64_t(63));
    EXPECT_EQ(d.channelOf(addr), 1u);
    // Bits above the top field are the row's high bits: still a bijection.
    EXPECT_EQ(d.decode(addr | (uint64_t(1) << 34)).row, 0x1234u | (uint64_t(1) << 16));
}

TEST(AddressMapping, EveryMappingIsABijection)
{
    for (const char* m : {"rarocobgbach", "chrobabgraco", "rochrababgco", "robgbachraco", "cochrobabgra"}) {
        DramConfig c = DramConfig::preset("gddr6");
        c.bankGroups = 4;
        c.rows = 1 << 14;
        c.addressMapping = m;
        const AddressDecoder d(c);
        std::mt19937_64 rng(1);
        for (int i = 0; i < 2000; ++i) {
            const uint64_t addr = (rng() % (uint64_t(1) << 36)) & ~uint64_t(c.burstBytes - 1);
            const DramAddress a = d.decode(addr);
            ASSERT_EQ(d.encode(a), addr) << m;
            ASSERT_EQ(d.channelOf(addr), a.channel) << m;
            ASSERT_LT(a.bank, c.banks) << m;
        }
    }
}

TEST(AddressMapping, BadStringsNameTheKey)
{
    const auto rejects = [](const char* mapping, uint64_t rows, const char* what) {
        DramConfig c = DramConfig::preset("ddr4");
        c.addressMapping = mapping;
        c.rows = rows;
        try {
            c.validate();
            ADD_FAILURE() << mapping << " accepted";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
        }
    };
    rejects("rocobach", 0, "dram.address_mapping");     // five fields
    rejects("rorobgbachco", 0, "dram.address_mapping"); // ro twice, ra missing
    rejects("xxrobgbachco", 0, "dram.address_mapping");
    rejects("chrobabgraco", 0, "dram.rows"); // ch has bits above ro
    DramConfig ok = DramConfig::preset("ddr4");
    ok.addressMapping = "rarochbgbaco"; // only ra (no bits) above ro: rows unbounded
    EXPECT_NO_THROW(ok.validate());
}
