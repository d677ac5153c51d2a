// Helpers of the DRAM model tests: a one-channel device, addresses by field,
// requests, and a master that feeds a DramModel with back-pressure.
#pragma once

#include <algorithm>
#include <vector>

#include <gtest/gtest.h>

#include "DramConfig.h"
#include "DramModel.h"

namespace grug::dramtest {

// gddr3 timings on one channel, no refresh: the analytical tests' device.
inline DramConfig oneChannel()
{
    DramConfig c = DramConfig::preset("gddr3");
    c.channels = 1;
    c.refresh = false;
    return c;
}

inline uint64_t ck(const DramConfig& c)
{
    return c.clockPs();
}

// Clocks -> ps for the config under test.
inline uint64_t clocks(const DramConfig& c, uint64_t n)
{
    return n * ck(c);
}

inline uint64_t idleClocks(const DramConfig& c)
{
    return c.tRcd + c.tCl + c.tBurst;
}

inline uint64_t at(const DramModel& m, uint32_t bank, uint64_t row, uint32_t column = 0, uint32_t channel = 0)
{
    DramAddress a;
    a.channel = channel;
    a.bank = bank;
    a.row = row;
    a.column = column;
    return m.decoder().encode(a);
}

inline DramRequest req(uint64_t id, uint64_t addr, uint64_t arrival, uint32_t bytes = 32)
{
    DramRequest r;
    r.id = id;
    r.addr = addr;
    r.bytes = bytes;
    r.arrivalPs = arrival;
    r.source = uint32_t(id % 7);
    return r;
}

// Feeds requests as a master with back-pressure would: a request enters at its
// arrival or, if its channel's queue is full, when room appears. step > 0 adds
// extra advance points (for slicing-invariance). Returns completions by id.
inline std::vector<DramCompletion> drive(DramModel& m, std::vector<DramRequest> reqs, uint64_t step = 0)
{
    std::stable_sort(reqs.begin(), reqs.end(),
                     [](const DramRequest& a, const DramRequest& b) { return a.arrivalPs < b.arrivalPs; });
    std::vector<DramCompletion> done;
    size_t i = 0;
    uint64_t now = 0;
    for (;;) {
        while (i < reqs.size() && reqs[i].arrivalPs <= now && m.canAccept(reqs[i].addr, reqs[i].bytes)) {
            DramRequest r = reqs[i++];
            r.arrivalPs = std::max(r.arrivalPs, now);
            m.enqueue(r);
        }
        uint64_t next = m.nextEventPs();
        if (i < reqs.size() && reqs[i].arrivalPs > now) next = std::min(next, reqs[i].arrivalPs);
        if (step > 0 && next != kNeverPs) next = std::min(next, now + step);
        if (next == kNeverPs) break;
        now = std::max(now, next);
        m.advanceTo(now, done);
    }
    EXPECT_EQ(i, reqs.size());
    EXPECT_EQ(done.size(), reqs.size());
    std::sort(done.begin(), done.end(), [](const DramCompletion& a, const DramCompletion& b) { return a.id < b.id; });
    return done;
}

inline uint64_t lastFinish(const std::vector<DramCompletion>& done)
{
    uint64_t t = 0;
    for (const DramCompletion& d : done) t = std::max(t, d.finishPs);
    return t;
}

} // namespace grug::dramtest
