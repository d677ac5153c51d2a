// Per-channel DRAM counters. The hot path only bumps integers; rates and means
// are derived once at the end (mean latency = totalLatencyPs / reads, mean queue
// occupancy = queueOccupancyPs / elapsed, utilisation = dataBusBusyPs / elapsed).
#pragma once

#include <algorithm>
#include <cstdint>

namespace grug {

// Per bank: bursts read and the row outcome of each (the first command it needed).
struct DramBankCounts {
    uint64_t bursts = 0, rowHits = 0, rowMisses = 0, rowEmpties = 0;
};

struct DramStats {
    uint64_t reads = 0; // requests (a request split over channels counts per channel)
    uint64_t bursts = 0;
    uint64_t bytes = 0;             // moved on the data bus (whole bursts)
    uint64_t rowHits = 0;           // per burst: the row was open
    uint64_t rowMisses = 0;         // another row was open: PRE needed
    uint64_t rowEmpties = 0;        // the bank was closed: ACT only
    uint64_t bankConflicts = 0;     // a miss/empty whose PRE/ACT waited on its bank's other-row activity
    uint64_t totalQueueDelayPs = 0; // arrival -> first command for the request
    uint64_t maxQueueDelayPs = 0;
    uint64_t totalLatencyPs = 0; // arrival -> finish
    uint64_t maxLatencyPs = 0;
    uint64_t queueOccupancyPs = 0; // integral of queued requests over time (entries x ps)
    uint64_t dataBusBusyPs = 0;
    uint64_t refreshes = 0;

    DramStats& operator+=(const DramStats& o)
    {
        reads += o.reads;
        bursts += o.bursts;
        bytes += o.bytes;
        rowHits += o.rowHits;
        rowMisses += o.rowMisses;
        rowEmpties += o.rowEmpties;
        bankConflicts += o.bankConflicts;
        totalQueueDelayPs += o.totalQueueDelayPs;
        maxQueueDelayPs = std::max(maxQueueDelayPs, o.maxQueueDelayPs);
        totalLatencyPs += o.totalLatencyPs;
        maxLatencyPs = std::max(maxLatencyPs, o.maxLatencyPs);
        queueOccupancyPs += o.queueOccupancyPs;
        dataBusBusyPs += o.dataBusBusyPs;
        refreshes += o.refreshes;
        return *this;
    }

    void addLatency(uint64_t ps)
    {
        totalLatencyPs += ps;
        maxLatencyPs = std::max(maxLatencyPs, ps);
    }
    void addQueueDelay(uint64_t ps)
    {
        totalQueueDelayPs += ps;
        maxQueueDelayPs = std::max(maxQueueDelayPs, ps);
    }
};

} // namespace grug
