// The interconnect kernel without SystemC, against hand-computed times (period
// 1 ns, 64 bytes per cycle, 4 cycles each way): round robin against fixed priority
// among simultaneous arrivals, one grant per cycle, FIFO response busy times, LT
// bookings in out-of-order call order filling gaps, AT = LT for an in-order
// sequence, and the stats counters.
#include <gtest/gtest.h>

#include <algorithm>
#include <utility>
#include <vector>

#include "InterconnectKernel.h"

using namespace grug;

namespace {

constexpr uint64_t kNever = InterconnectKernel::kNever;

InterconnectConfig cfg(bool roundRobin = true, bool ltContention = true)
{
    InterconnectConfig c;
    c.periodPs = 1000;
    c.bytesPerCycle = 64;
    c.latencyCycles = 4;
    c.roundRobin = roundRobin;
    c.ltContention = ltContention;
    c.windowPs = 2000;
    return c;
}

struct Arrival {
    uint32_t requester;
    uint64_t arrivePs;
};

// Drives AT as the wrapper's Sequencer does: at each arrival or requested wake-up
// (the earlier one), the arrivals of that instant enter, then one arbitration.
// Returns each request's grant time (token = index in `in`, which is in time order).
std::vector<uint64_t> atGrants(InterconnectKernel& k, const std::vector<Arrival>& in)
{
    std::vector<uint64_t> grant(in.size(), kNever);
    size_t i = 0;
    uint64_t wake = kNever;
    while (i < in.size() || wake != kNever) {
        const uint64_t t = std::min(i < in.size() ? in[i].arrivePs : kNever, wake);
        for (; i < in.size() && in[i].arrivePs == t; ++i) k.request(in[i].requester, i, t, t);
        const InterconnectKernel::Grant g = k.arbitrate(t);
        if (g.granted) {
            EXPECT_EQ(g.requester, in[g.token].requester);
            EXPECT_EQ(g.deliverPs, t + k.latencyPs());
            grant[g.token] = t;
        }
        wake = g.wakePs;
    }
    return grant;
}

// The same for the response channel: (bytes, arrival) in time order; each one's delivery time.
std::vector<uint64_t> atResponses(InterconnectKernel& k, const std::vector<std::pair<uint64_t, uint64_t>>& in)
{
    std::vector<uint64_t> deliver(in.size(), kNever);
    size_t i = 0;
    uint64_t wake = kNever;
    while (i < in.size() || wake != kNever) {
        const uint64_t t = std::min(i < in.size() ? in[i].second : kNever, wake);
        for (; i < in.size() && in[i].second == t; ++i) k.response(i, in[i].first, t);
        const InterconnectKernel::Send s = k.respond(t);
        if (s.sent) deliver[s.token] = s.deliverPs;
        wake = s.wakePs;
    }
    return deliver;
}

} // namespace

TEST(InterconnectKernel, Rules)
{
    const InterconnectKernel k(cfg(), 1);
    EXPECT_EQ(k.latencyPs(), 4000u);
    EXPECT_EQ(k.requestSlotPs(), 1000u);
    EXPECT_EQ(k.responseBusyPs(0), 0u);
    EXPECT_EQ(k.responseBusyPs(1), 1000u);
    EXPECT_EQ(k.responseBusyPs(64), 1000u);
    EXPECT_EQ(k.responseBusyPs(65), 2000u);
    EXPECT_EQ(k.responseBusyPs(200), 4000u);
}

TEST(InterconnectKernel, RoundRobinAmongSimultaneousArrivals)
{
    // Requester 0 has two requests, 1 and 2 one each, all at t = 0.
    const std::vector<Arrival> in = {{0, 0}, {1, 0}, {2, 0}, {0, 0}};
    InterconnectKernel k(cfg(true), 3);
    EXPECT_EQ(atGrants(k, in), (std::vector<uint64_t>{0, 1000, 2000, 3000}));
    EXPECT_EQ(k.requestsPerRequester(), (std::vector<uint64_t>{2, 1, 1}));
    EXPECT_EQ(k.requestWait().sumPs(), 0u + 1000 + 2000 + 3000);
}

TEST(InterconnectKernel, FixedPriorityServesTheLowestIndexFirst)
{
    const std::vector<Arrival> in = {{0, 0}, {1, 0}, {2, 0}, {0, 0}};
    InterconnectKernel k(cfg(false), 3);
    // Requester 0's second request goes before 1 and 2.
    EXPECT_EQ(atGrants(k, in), (std::vector<uint64_t>{0, 2000, 3000, 1000}));
    EXPECT_EQ(k.requestWait().sumPs(), 0u + 2000 + 3000 + 1000);
}

TEST(InterconnectKernel, RoundRobinPointerSkipsEmptyQueuesAndWraps)
{
    // Granting 2 moves the pointer to 0 (wraps); with 1 empty, 0 then 2 alternate.
    const std::vector<Arrival> in = {{2, 0}, {0, 0}, {2, 0}, {0, 0}, {2, 0}};
    InterconnectKernel k(cfg(true), 3);
    // t=0: pointer 0 -> 0 (token 1); 1000: pointer 1, empty -> 2 (token 0); 2000: 0 (token 3); 3000: 2; 4000: 2.
    EXPECT_EQ(atGrants(k, in), (std::vector<uint64_t>{1000, 0, 3000, 2000, 4000}));
}

TEST(InterconnectKernel, OneGrantPerCycle)
{
    InterconnectKernel k(cfg(), 2);
    k.request(0, 7, 0, 0);
    k.request(1, 8, 0, 0);
    const InterconnectKernel::Grant a = k.arbitrate(0);
    ASSERT_TRUE(a.granted);
    EXPECT_EQ(a.token, 7u);
    EXPECT_EQ(a.deliverPs, 4000u);
    EXPECT_EQ(a.wakePs, 1000u);
    EXPECT_EQ(k.requestQueueLevel(), 1u);
    const InterconnectKernel::Grant b = k.arbitrate(500); // channel busy until 1000
    EXPECT_FALSE(b.granted);
    EXPECT_EQ(b.wakePs, 1000u);
    const InterconnectKernel::Grant c = k.arbitrate(1000);
    ASSERT_TRUE(c.granted);
    EXPECT_EQ(c.token, 8u);
    EXPECT_EQ(c.requester, 1u);
    EXPECT_EQ(c.wakePs, kNever) << "nothing left to arbitrate";
}

TEST(InterconnectKernel, AHeadThatHasNotArrivedIsNotGranted)
{
    InterconnectKernel k(cfg(), 1);
    k.request(0, 1, 0, 2500); // accepted at 0, arrives at 2500 (the initiator's delay)
    const InterconnectKernel::Grant g = k.arbitrate(0);
    EXPECT_FALSE(g.granted);
    EXPECT_EQ(g.wakePs, 2500u);
    const InterconnectKernel::Grant h = k.arbitrate(2500);
    ASSERT_TRUE(h.granted);
    EXPECT_EQ(h.deliverPs, 6500u);
    EXPECT_EQ(k.requestWait().sumPs(), 0u);
}

TEST(InterconnectKernel, ResponsesAreFifoWithBusyTimeByBytes)
{
    InterconnectKernel k(cfg(), 1);
    k.response(1, 64, 0);
    k.response(2, 100, 0);
    k.response(3, 1, 0);
    const InterconnectKernel::Send a = k.respond(0);
    ASSERT_TRUE(a.sent);
    EXPECT_EQ(a.token, 1u);
    EXPECT_EQ(a.deliverPs, 0u + 1000 + 4000);
    EXPECT_EQ(a.wakePs, 1000u);
    const InterconnectKernel::Send b = k.respond(1000);
    ASSERT_TRUE(b.sent);
    EXPECT_EQ(b.token, 2u);
    EXPECT_EQ(b.deliverPs, 1000u + 2000 + 4000); // 100 bytes: 2 cycles
    EXPECT_EQ(b.wakePs, 3000u);
    const InterconnectKernel::Send busy = k.respond(2000);
    EXPECT_FALSE(busy.sent);
    EXPECT_EQ(busy.wakePs, 3000u);
    const InterconnectKernel::Send c = k.respond(3000);
    ASSERT_TRUE(c.sent);
    EXPECT_EQ(c.token, 3u);
    EXPECT_EQ(c.deliverPs, 3000u + 1000 + 4000);
    EXPECT_EQ(c.wakePs, kNever);
    EXPECT_FALSE(k.respond(3000).sent);
    EXPECT_EQ(k.responseWait().sumPs(), 0u + 1000 + 3000);
    EXPECT_EQ(k.bytes(), 165u);
    EXPECT_EQ(k.responseBusyTotalPs(), 4000u);
}

TEST(InterconnectKernel, LtRequestsOutOfOrderFillGaps)
{
    InterconnectKernel k(cfg(), 3);
    EXPECT_EQ(k.ltRequest(0, 0, 5000), 9000u);  // a core far ahead books first
    EXPECT_EQ(k.ltRequest(1, 0, 2000), 6000u);  // an earlier one is not queued behind it
    EXPECT_EQ(k.ltRequest(2, 0, 5000), 10000u); // [5000, 6000) is taken: 1 ns wait
    EXPECT_EQ(k.ltRequest(0, 0, 2500), 7000u);  // behind [2000, 3000), before 5000
    EXPECT_EQ(k.requestWait().sumPs(), 1000u + 500);
    EXPECT_EQ(k.requestWait().count(), 4u);
    EXPECT_EQ(k.requestsPerRequester(), (std::vector<uint64_t>{2, 1, 1}));
}

// LT books whole cycles from the clock edge at or after a request's time, so bookings
// made out of order leave no gap shorter than a cycle between them. Six requests
// 1.5 cycles apart, booked first, used to leave six half-cycle slivers that three
// later-booked requests at 0 could not use: they went after the last (8500, 9500,
// 10500) and the channel carried nine requests in 11.5 cycles, where AT's arbiter
// (time order) carries them in nine. Now the three take the free cycles between.
// The price: an off-grid request on an idle channel waits for the next edge.
TEST(InterconnectKernel, LtBookingsOutOfOrderLeaveNoSliversOfCycles)
{
    InterconnectKernel k(cfg(), 3);
    for (uint64_t t : {0, 1500, 3000, 4500, 6000, 7500}) k.ltRequest(0, 0, t);
    std::vector<uint64_t> later;
    for (int i = 0; i < 3; ++i) later.push_back(k.ltRequest(1, 0, 0) - k.latencyPs());
    EXPECT_EQ(later, (std::vector<uint64_t>{1000, 4000, 7000})) << "the free cycles before 8000, not after 8500";
    EXPECT_EQ(k.ltRequest(2, 0, 10300) - k.latencyPs(), 11000u) << "the next clock edge (AT: 10300)";
    // Responses alike: a 64-byte response at 2200 takes the cycle at 3000.
    EXPECT_EQ(k.ltResponse(64, 0, 2200), 3000u + 1000 + 4000);
}

TEST(InterconnectKernel, LtResponsesOutOfOrderFillGaps)
{
    InterconnectKernel k(cfg(), 1);
    EXPECT_EQ(k.ltResponse(128, 0, 10000), 10000u + 2000 + 4000); // [10000, 12000)
    EXPECT_EQ(k.ltResponse(64, 0, 8000), 8000u + 1000 + 4000);    // [8000, 9000) is free
    EXPECT_EQ(k.ltResponse(64, 0, 9500), 12000u + 1000 + 4000);   // no 1 ns gap before 12000
    EXPECT_EQ(k.responseWait().sumPs(), 2500u);
    EXPECT_EQ(k.bytes(), 256u);
    EXPECT_EQ(k.responseBusyTotalPs(), 4000u);
}

TEST(InterconnectKernel, LtWithoutContentionPaysLatenciesOnly)
{
    InterconnectKernel k(cfg(true, false), 2);
    EXPECT_EQ(k.ltRequest(0, 0, 1000), 5000u);
    EXPECT_EQ(k.ltRequest(1, 0, 1000), 5000u);
    EXPECT_EQ(k.ltResponse(128, 0, 7000), 7000u + 2000 + 4000);
    EXPECT_EQ(k.ltResponse(128, 0, 7000), 7000u + 2000 + 4000);
    EXPECT_EQ(k.requests(), 2u);
    EXPECT_EQ(k.requestWait().count(), 0u) << "no waits are recorded without contention";
    EXPECT_EQ(k.responseWait().count(), 0u);
    EXPECT_EQ(k.responseBusyTotalPs(), 4000u);
}

TEST(InterconnectKernel, AtAndLtAgreeOnAnInOrderSequence)
{
    const std::vector<Arrival> in = {{0, 0}, {1, 0}, {2, 300}, {0, 2500}, {1, 6000}, {2, 6200}};
    const std::vector<uint64_t> want = {0, 1000, 2000, 3000, 6000, 7000};
    InterconnectKernel at(cfg(), 3), lt(cfg(), 3);
    EXPECT_EQ(atGrants(at, in), want);
    std::vector<uint64_t> ltGrants;
    for (const Arrival& a : in) ltGrants.push_back(lt.ltRequest(a.requester, 0, a.arrivePs) - lt.latencyPs());
    EXPECT_EQ(ltGrants, want);
    EXPECT_EQ(at.requestWait().sumPs(), lt.requestWait().sumPs());
    EXPECT_EQ(at.requestsPerRequester(), lt.requestsPerRequester());

    // Responses: (bytes, arrival) 64 B at 0, 200 B at 500, 64 B at 5000.
    const std::vector<std::pair<uint64_t, uint64_t>> resp = {{64, 0}, {200, 500}, {64, 5000}};
    const std::vector<uint64_t> wantResp = {5000, 1000 + 4000 + 4000, 5000 + 1000 + 4000};
    EXPECT_EQ(atResponses(at, resp), wantResp);
    std::vector<uint64_t> ltResp;
    for (const auto& [bytes, t] : resp) ltResp.push_back(lt.ltResponse(bytes, 0, t));
    EXPECT_EQ(ltResp, wantResp);
    EXPECT_EQ(at.responseWait().sumPs(), 500u);
    EXPECT_EQ(lt.responseWait().sumPs(), 500u);
}

TEST(InterconnectKernel, Stats)
{
    InterconnectKernel k(cfg(), 3);
    atGrants(k, {{0, 0}, {1, 0}, {2, 0}, {0, 0}});
    k.response(0, 128, 4000);
    k.respond(4000);
    const nlohmann::json s = stats::toJson(k.report(8000));
    EXPECT_EQ(s["requests"], 4u);
    EXPECT_EQ(s["bytes"], 128u);
    EXPECT_EQ(s["requests_per_requester"], (std::vector<uint64_t>{2, 1, 1}));
    EXPECT_DOUBLE_EQ(s["peak_gbps"].get<double>(), 64.0);
    EXPECT_DOUBLE_EQ(s["bandwidth_gbps"].get<double>(), 16.0); // 128 bytes in 8 ns
    EXPECT_DOUBLE_EQ(s["utilisation"].get<double>(), 2000.0 / 8000.0);
    EXPECT_EQ(s["request_wait"]["count"], 4u);
    EXPECT_DOUBLE_EQ(s["request_wait"]["total_ns"].get<double>(), 6.0);
    EXPECT_DOUBLE_EQ(s["request_wait"]["max_ns"].get<double>(), 3.0);
    // Waits of 0, 1, 2 and 3 cycles: log2 buckets 0, 1, 2, 2.
    EXPECT_EQ(s["request_wait"]["histogram_log2_cycles"], (std::vector<uint64_t>{1, 1, 2}));
    EXPECT_EQ(s["response_wait"]["count"], 1u);
    EXPECT_EQ(s["request_queue_max"], 4u);
    // Queued: 3 in [0, 1000), 2 to 2000, 1 to 3000: 6000 ps over 8000 ps.
    EXPECT_DOUBLE_EQ(s["request_queue_mean"].get<double>(), 0.75);
    // 2000 ps windows, closed as the queue changes: 3 + 2 queued ns in the first (the
    // second has not closed: no change after 3000).
    EXPECT_EQ(s["request_queue_series"], (std::vector<double>{2.5}));
}
