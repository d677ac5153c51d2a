// One DRAM channel of the banked model: a request queue, a per-bank scheduler
// (FR-FCFS or FCFS), the command bus, the data bus and refresh, over a
// TimingChecker. Time only moves when the caller says so: nextEventPs() is the
// next moment anything can happen, computed as data, and advanceTo() commits
// every command up to a time. No SystemC.
//
// Scheduling, as DRAMSys's bank machines and command multiplexer:
//   - each bank picks a burst: FR-FCFS the oldest burst hitting its open row,
//     else the oldest burst for the bank; FCFS always the oldest for the bank;
//   - the burst's next command is RD (row hit), PRE (other row open) or ACT;
//   - among commands ready at a clock edge the command bus grants one: FR-FCFS
//     a RD first, then the oldest; FCFS the oldest;
//   - once a refresh is due (every tREFI) nothing else issues until PREA and REF.
// A request becomes visible at the first clock edge at or after its arrival;
// age is (arrival, enqueue order). Results depend only on the requests, not on
// how the caller slices advanceTo(), except that a request enqueued at time t
// after advanceTo(t) cannot take a command slot at t that was already granted.
#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <vector>

#include "AddressDecoder.h"
#include "DramConfig.h"
#include "DramStats.h"
#include "DramTypes.h"
#include "IntervalUnion.h"
#include "TimingChecker.h"

namespace grug {

class DramChannel {
public:
    DramChannel(const DramConfig& cfg, uint32_t index);

    bool canAccept() const { return m_queuedRequests < m_cfg.queueDepth; }
    // Every burst of r must belong to this channel (use DramModel otherwise).
    void enqueue(const DramRequest& r);
    // The bursts of r that live in this channel, already decoded; r completes here
    // when the last of them has been transferred.
    void enqueueBursts(const DramRequest& r, const std::vector<DramAddress>& bursts);

    uint64_t nextEventPs() const;
    void advanceTo(uint64_t nowPs, std::vector<DramCompletion>& done);

    const DramStats& stats() const { return m_stats; }
    const std::vector<DramBankCounts>& bankCounts() const { return m_bankCounts; }
    // Time in [0, endPs) with at least one bank open or a refresh running (the
    // active-standby residency of the energy model); the rest is precharged standby.
    uint64_t activeResidencyPs(uint64_t endPs) const;
    uint32_t queuedRequests() const { return m_queuedRequests; }
    double peakBytesPerSecond() const { return m_cfg.channelPeakBytesPerSecond(); }
    const TimingChecker& checker() const { return m_checker; }

private:
    struct Burst {            // one queued burst, in age order in m_queue
        uint64_t request = 0; // key into m_requests
        uint64_t arrivalPs = 0;
        uint64_t visiblePs = 0;
        uint32_t bank = 0;
        uint64_t row = 0;
        bool started = false; // its first command has issued (row outcome counted)
    };
    struct Pending {
        DramRequest req;
        uint32_t burstsLeft = 0; // not yet read
        uint64_t finishPs = 0;
        bool started = false;
    };
    struct Choice {
        bool found = false;
        DramCommand cmd = DramCommand::Act;
        uint64_t t = kNeverPs;
        uint32_t bank = 0;
        size_t burst = 0; // index into m_queue (bank commands only)
    };

    Choice findNext() const;
    // findNext(), remembered until the queue or the banks change.
    const Choice& nextCommand() const;
    DramCommand commandFor(const Burst& b) const;
    bool autoPrecharge(size_t burst) const;
    void commit(const Choice& c);

    DramConfig m_cfg;
    DramTimingPs m_t;
    uint32_t m_index;
    AddressDecoder m_decoder;
    TimingChecker m_checker;
    std::vector<Burst> m_queue;
    std::map<uint64_t, Pending> m_requests; // queued or in flight, by enqueue sequence
    // Requests whose last burst has been read, by (finish time, sequence): the next
    // completions without scanning m_requests.
    std::set<std::pair<uint64_t, uint64_t>> m_finishing;
    uint64_t m_nextSeq = 0;
    uint32_t m_queuedRequests = 0; // requests with bursts still to read
    uint64_t m_nowPs = 0;
    uint64_t m_nextRefreshPs = kNeverPs;
    DramStats m_stats;
    std::vector<DramBankCounts> m_bankCounts;
    IntervalUnion m_active;             // banks open, refreshes
    std::vector<uint64_t> m_openSince;  // per bank: its ACT, while open
    mutable std::vector<size_t> m_pick; // findNext's per-bank choice; scratch, kept to avoid allocation
    mutable Choice m_next;
    mutable bool m_nextValid = false;
};

} // namespace grug
