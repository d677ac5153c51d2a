// The loosely-timed DRAM: no events and no scheduler queue. reserve() answers at once
// when a request would finish. With contention, the banked model books on
// calendars in any call order (DramCalendar: row epochs per bank, data-bus slots
// per channel, row hits served in an open row as FR-FCFS would) behind a bounded
// controller queue per channel (back-pressure, as the banked model's queueDepth); an
// unloaded request costs exactly what the banked model charges. With contention off every
// request sees an idle, precharged DRAM, whatever the load. The fixed model books
// its one pipe on a busy-until time. No SystemC.
#pragma once

#include <cstdint>
#include <vector>

#include "AddressDecoder.h"
#include "ControllerQueue.h"
#include "DramCalendar.h"
#include "DramConfig.h"
#include "DramStats.h"
#include "TimingChecker.h"

namespace grug {

class DramReservation {
public:
    DramReservation(const DramConfig& cfg, bool contention);

    // Completion time of a read of `bytes` at addr issued at nowPs.
    uint64_t reserve(uint64_t addr, uint32_t bytes, uint64_t nowPs);

    // Nothing will be reserved before t any more (the kernel's time): bookings that
    // cannot matter are forgotten.
    void prune(uint64_t t);

    // Per channel; queueing and occupancy figures stay zero (there is no queue).
    const DramStats& stats(uint32_t channel) const { return m_stats.at(channel); }
    DramStats stats() const;
    // Per bank of a channel (contention on; empty otherwise).
    std::vector<DramBankCounts> bankCounts(uint32_t channel) const;
    // Time in [0, endPs) with a row open or refreshing (contention on; 0 otherwise).
    uint64_t activeResidencyPs(uint32_t channel, uint64_t endPs) const;
    bool contention() const { return m_contention; }
    // The bursts of the last reserve() of the banked model, decoded (empty for the fixed model).
    const std::vector<DramAddress>& bursts() const { return m_bursts; }

private:
    uint64_t reserveFixed(uint32_t bytes, uint64_t nowPs);
    // Books one burst on an idle channel copy; returns when its data has been transferred.
    uint64_t reserveIdleBurst(TimingChecker& ck, DramStats& st, const DramAddress& a, bool autoPre, uint64_t t);

    DramConfig m_cfg;
    DramTimingPs m_t;
    bool m_contention;
    AddressDecoder m_decoder;
    DramCalendar m_calendar; // contention on
    uint64_t m_requests = 0;
    // Contention on: the controller queue of each channel, as the banked model bounds
    // it (queueDepth requests whose last burst has not been read yet); pruned every
    // 64 DRAM clocks of the kernel's time.
    std::vector<ControllerQueue> m_queued;
    uint64_t m_nextQueuePrune = 0;
    std::vector<DramAddress> m_bursts; // scratch, per request
    std::vector<uint32_t> m_chans;     // scratch: the channels of the request, each once
    std::vector<uint8_t> m_touched;    // scratch: per channel, zero between requests
    std::vector<uint64_t> m_lastRd;    // scratch: per channel, the request's last RD
    std::vector<DramStats> m_stats;
    TimingChecker m_fresh;             // an idle, precharged channel
    std::vector<TimingChecker> m_idle; // contention off: scratch channels, reset per request
    uint64_t m_pipeFreePs = 0;         // fixed model
};

} // namespace grug
