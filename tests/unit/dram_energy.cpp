// DRAM energy by the IDD method, closed form: one activate + read + precharge, idle
// standby, additivity over channels, and the residency AT and LT measure for it.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "DramEnergy.h"
#include "IntervalUnion.h"
#include "DramReservation.h"
#include "DramTestUtil.h"

using namespace grug;
using namespace grug::dramtest;

namespace {

DramActivity activityOf(const DramChannel& ch, uint64_t endPs)
{
    const DramStats& s = ch.stats();
    DramActivity a;
    a.activates = s.rowMisses + s.rowEmpties;
    a.readBursts = s.bursts;
    a.refreshes = s.refreshes;
    a.activePs = ch.activeResidencyPs(endPs);
    a.prechargedPs = endPs - a.activePs;
    return a;
}

} // namespace

// IDD0 over tRC less the standby it already includes, per ACT-PRE pair; (IDD4R -
// IDD3N) over a burst, per read; to the picojoule.
TEST(DramEnergy, OneActivateReadPrechargeIsTheFormula)
{
    DramConfig c = oneChannel(); // gddr3 timings: 909 ps clock, tRAS 28, tRP 12, burst 2
    c.pagePolicy = DramPagePolicy::Closed;
    c.power = DramPower{1.5, 100, 40, 50, 300, 280, 200, 2, 0};
    DramModel m(c);
    const auto done = drive(m, {req(1, at(m, 2, 9), 0)});
    const uint64_t end = clocks(c, 200);
    const DramActivity a = activityOf(m.channel(0), end);
    EXPECT_EQ(a.activates, 1u);
    EXPECT_EQ(a.readBursts, 1u);
    EXPECT_EQ(a.activePs, clocks(c, c.tRas));     // ACT at 0, auto-precharge at tRAS
    const double ck = double(c.clockPs()) * 1e-3; // ns
    const double act = 1.5 * (100 * (28 + 12) * ck - (50 * 28 * ck + 40 * 12 * ck)) * 2;
    const double rd = 1.5 * (300 - 50) * c.tBurst * ck * 2;
    const DramEnergyPj e = dramEnergy(c.power, c, a);
    EXPECT_NEAR(e.activate, act, 0.5);
    EXPECT_NEAR(e.read, rd, 0.5);
    EXPECT_NEAR(e.activeStandby, 1.5 * 50 * 28 * ck * 2, 0.5);
    EXPECT_NEAR(e.prechargedStandby, 1.5 * 40 * (200 - 28) * ck * 2, 0.5);
    EXPECT_DOUBLE_EQ(e.refresh, 0.0);
}

TEST(DramEnergy, IdleStandbyIsIdd2nTimesVddTimesTime)
{
    DramConfig c = oneChannel();
    c.power.vdd = 1.2, c.power.idd2n = 37, c.power.devices = 4;
    DramModel m(c);
    std::vector<DramCompletion> done;
    const uint64_t end = 1000000; // 1 us
    m.advanceTo(end, done);
    const DramActivity a = activityOf(m.channel(0), end);
    EXPECT_EQ(a.activePs, 0u);
    const DramEnergyPj e = dramEnergy(c.power, c, a);
    EXPECT_NEAR(e.total(), 37 * 1.2 * 1000.0 * 4, 1e-6); // mA x V x ns = pJ
}

// Two channels fed together cost what each costs fed alone.
TEST(DramEnergy, EnergyAddsUpOverChannels)
{
    DramConfig two = oneChannel();
    two.channels = 2;
    two.refresh = true;
    DramConfig one = oneChannel();
    one.refresh = true;
    DramModel both(two);
    std::vector<DramRequest> all, ch0, ch1;
    for (uint64_t i = 0; i < 200; ++i) {
        const uint32_t channel = uint32_t(i % 2), bank = uint32_t(i * 3 % 8);
        const uint64_t row = i / 7 % 4, t = i * 40 * two.clockPs();
        all.push_back(req(i, at(both, bank, row, 0, channel), t));
        DramModel probe(one);
        (channel ? ch1 : ch0).push_back(req(i, at(probe, bank, row), t));
    }
    drive(both, all);
    DramModel m0(one), m1(one);
    drive(m0, ch0);
    drive(m1, ch1);
    const uint64_t end = 2 * 200 * 40 * two.clockPs();
    std::vector<DramCompletion> rest;
    for (DramModel* m : {&both, &m0, &m1}) m->advanceTo(end, rest); // refreshes up to the end
    DramEnergyPj sum = dramEnergy(one.power, one, activityOf(m0.channel(0), end));
    sum += dramEnergy(one.power, one, activityOf(m1.channel(0), end));
    DramEnergyPj whole = dramEnergy(two.power, two, activityOf(both.channel(0), end));
    whole += dramEnergy(two.power, two, activityOf(both.channel(1), end));
    EXPECT_NEAR(whole.total(), sum.total(), 1e-6 * sum.total());
    EXPECT_NEAR(whole.activate, sum.activate, 1e-6 * sum.total());
    EXPECT_GT(whole.refresh, 0.0);
}

// The calendar's bank-open residency equals the controller's on a sparse stream.
TEST(DramEnergy, LtResidencyMatchesAtOnASparseStream)
{
    for (DramPagePolicy page : {DramPagePolicy::Open, DramPagePolicy::Closed}) {
        DramConfig c = oneChannel();
        c.pagePolicy = page;
        DramModel m(c);
        DramReservation lt(c, true);
        std::vector<DramRequest> reqs;
        for (uint64_t i = 0; i < 100; ++i)
            reqs.push_back(req(i, at(m, uint32_t(i % 3), i / 5 % 2), i * clocks(c, 300)));
        drive(m, reqs);
        for (const DramRequest& r : reqs) lt.reserve(r.addr, r.bytes, r.arrivalPs);
        const uint64_t end = clocks(c, 100 * 300 + 1000);
        EXPECT_EQ(lt.activeResidencyPs(0, end), m.channel(0).activeResidencyPs(end)) << int(page);
        EXPECT_GT(m.channel(0).activeResidencyPs(end), 0u);
    }
}

// The active-standby residency's union of open intervals (also the LT DRAM queue's
// known-full times), added in any order and settled as time passes, against a bitmap
// of covered time units.
TEST(DramEnergy, IntervalUnionAgreesWithABruteForceCover)
{
    for (uint64_t seed = 1; seed <= 20; ++seed) {
        uint64_t s = seed;
        auto next = [&s](uint64_t n) {
            s = s * 6364136223846793005ull + 1442695040888963407ull;
            return (s >> 33) % n;
        };
        IntervalUnion u;
        std::vector<bool> cover(3000, false);
        uint64_t floor = 0; // settle time: nothing added later starts before it
        for (int i = 0; i < 400; ++i) {
            const uint64_t b = floor + next(400), e = b + next(40); // some empty
            u.add(b, e);
            for (uint64_t k = b; k < e; ++k) cover[k] = true;
            if (i % 30 == 29) u.settle(floor += next(50));
            const uint64_t until = floor + next(500);
            uint64_t want = 0;
            for (uint64_t k = 0; k < until; ++k) want += cover[k];
            ASSERT_EQ(u.length(until), want) << "seed " << seed << " step " << i;
            // endAt: the end of the run of covered units that holds t, or t.
            const uint64_t t = floor + next(500);
            uint64_t end = t;
            while (end < cover.size() && cover[end]) ++end;
            ASSERT_EQ(u.endAt(t), end) << "seed " << seed << " step " << i << " at " << t;
        }
    }
}
