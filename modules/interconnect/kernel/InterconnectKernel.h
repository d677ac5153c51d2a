// The interconnect's rules as data (no SystemC): a request channel that grants one
// request per cycle, a fixed latency each way, and a response channel of
// bytesPerCycle that returns data in FIFO order. Rules (times in picoseconds):
//  * A grant holds the request channel for one period (requestSlotPs): one grant
//    per cycle. Among the queue heads that have arrived, round robin takes the first
//    from the requester after the last one granted; fixed priority the lowest index.
//  * A response holds the response channel for ceil(bytes / bytesPerCycle) periods
//    (responseBusyPs) and reaches the requester that long plus the latency later.
//  * Each way costs latencyCycles periods (latencyPs).
// AT calls request()/arbitrate() and response()/respond() in time order: the kernel
// holds the queues (of the caller's tokens) and says what to grant or send and when
// to decide next. LT calls ltRequest()/ltResponse() in any order (cores run up to a
// quantum apart): they book the request and response channels on gap-filling
// calendars in call order (there is no arbiter), or with ltContention = false pay
// the latencies only. LT books whole cycles, from the clock edge at or after a
// request's time (alignUp): bookings made out of order at times off the clock grid
// (a core's issue follows a DRAM response, on the DRAM's clock) used to leave gaps
// shorter than a cycle between them that no booking could use, which took up to 5 % of a
// saturated channel's capacity that AT's arbiter, deciding in time order, never loses.
// The price is up to a cycle for an off-grid request on an idle channel.
// Both keep the same counters and produce the same stats.
#pragma once

#include <cstdint>
#include <deque>
#include <vector>

#include "Calendar.h"
#include "Clock.h"
#include "ConfigSchema.h"
#include "InterconnectReport.h"
#include "WaitStats.h"

namespace grug {

struct InterconnectConfig {
    uint64_t periodPs = 1000;
    uint32_t bytesPerCycle = 64;
    uint32_t latencyCycles = 4;
    bool roundRobin = true;
    bool ltContention = true;
    uint64_t windowPs = 1000000;

    // [interconnect] (ConfigSchema.h); the period, the window and ltContention come
    // from [core], [stats] and [lt].
    template <class V> void describe(V& v)
    {
        v.count("bytes_per_cycle", bytesPerCycle, 1, 65536, "Interconnect bandwidth in bytes per core cycle.");
        v.count("latency_cycles", latencyCycles, 0, kMaxConfigCycles, "Interconnect traversal latency in core cycles.");
        v.choice("arbitration", roundRobin, Choices<bool>{{"round_robin", true}, {"fixed_priority", false}},
                 "Arbitration between cores in AT: round robin, or fixed priority (lower core index "
                 "first). LT has no arbiter: each request books the earliest free slot of the "
                 "request and response calendars in call order, so LT refuses fixed_priority.");
    }
};

class InterconnectKernel {
public:
    static constexpr uint64_t kNever = UINT64_MAX;

    InterconnectKernel(const InterconnectConfig& cfg, uint32_t requesters);
    const InterconnectConfig& config() const { return m_cfg; }

    // --- the rules ---
    uint64_t latencyPs() const { return uint64_t(m_cfg.latencyCycles) * m_cfg.periodPs; }
    uint64_t requestSlotPs() const { return m_cfg.periodPs; }
    // The clock edge at or after t (LT books whole cycles).
    uint64_t alignUp(uint64_t t) const { return clockEdgeAtOrAfter(t, m_cfg.periodPs); }
    uint64_t responseBusyPs(uint64_t bytes) const
    {
        return (bytes + m_cfg.bytesPerCycle - 1) / m_cfg.bytesPerCycle * m_cfg.periodPs;
    }

    // --- AT: calls in time order ---
    // A request of `requester` (token: the caller's handle) accepted at nowPs that
    // arrives at arrivePs >= nowPs; decide (arbitrate) at arrivePs.
    void request(uint32_t requester, uint64_t token, uint64_t nowPs, uint64_t arrivePs);
    struct Grant {
        bool granted = false;
        uint64_t token = 0;
        uint32_t requester = 0;
        uint64_t deliverPs = 0;   // when it reaches the memory side (nowPs + latency)
        uint64_t wakePs = kNever; // when to arbitrate next (kNever: nothing queued)
    };
    // At most one grant per call; none while the channel is busy or no head has arrived.
    Grant arbitrate(uint64_t nowPs);
    // A response of `bytes` back from the memory side at nowPs, into the FIFO; decide (respond) now.
    void response(uint64_t token, uint64_t bytes, uint64_t nowPs);
    struct Send {
        bool sent = false;
        uint64_t token = 0;
        uint64_t deliverPs = 0;   // when it reaches the requester (nowPs + busy + latency)
        uint64_t wakePs = kNever; // when to respond next (kNever: nothing queued)
    };
    Send respond(uint64_t nowPs);
    uint64_t requestQueueLevel() const { return m_reqOcc.level(); } // queued, not yet granted

    // --- LT: calls in any order; nowPs is the kernel's time (nothing is booked before it) ---
    // The request at tPs: when it reaches the memory side.
    uint64_t ltRequest(uint32_t requester, uint64_t nowPs, uint64_t tPs);
    // The response of `bytes` back from the memory side at tPs: when it reaches the requester.
    uint64_t ltResponse(uint64_t bytes, uint64_t nowPs, uint64_t tPs);

    // --- counters ---
    uint64_t requests() const { return m_requests; }
    uint64_t bytes() const { return m_bytes; }
    uint64_t responseBusyTotalPs() const { return m_respBusyPs; }
    const std::vector<uint64_t>& requestsPerRequester() const { return m_perRequester; }
    const WaitStats& requestWait() const { return m_reqWait; }
    const WaitStats& responseWait() const { return m_respWait; }
    InterconnectReport report(uint64_t endPs) const; // stats.json timed.interconnect

private:
    struct Queued {
        uint64_t token = 0, arrivePs = 0;
        uint64_t bytes = 0; // responses only
    };
    void countGrant(uint32_t requester);
    uint64_t countResponse(uint64_t bytes); // returns the busy time
    int pickHead(uint64_t nowPs) const;     // the queue to grant from, or -1

    InterconnectConfig m_cfg;
    std::vector<std::deque<Queued>> m_queues;   // AT: per requester
    std::deque<Queued> m_respQueue;             // AT: FIFO
    uint32_t m_next = 0;                        // AT: round-robin pointer
    uint64_t m_reqFreePs = 0, m_respFreePs = 0; // AT: channels busy until
    Calendar m_reqCal, m_respCal;               // LT bookings (requests arrive out of order there), a period or more
    WaitStats m_reqWait, m_respWait;
    Occupancy m_reqOcc, m_respOcc;
    uint64_t m_bytes = 0, m_requests = 0, m_respBusyPs = 0;
    std::vector<uint64_t> m_perRequester;
};

} // namespace grug
