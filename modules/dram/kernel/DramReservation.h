// The loosely-timed DRAM: no queues and no events. reserve() answers at once
// when a request would finish, by booking the resources it needs in call order:
// per bank the open row and its ACT/RD/PRE windows, per channel the data bus
// ("busy until" times in a TimingChecker without a command bus). Later calls
// queue behind earlier bookings but never reorder, so contention is
// approximate; an unloaded request costs exactly what the banked model charges.
// With contention off every request sees an idle, precharged DRAM, whatever
// the load. The fixed model books its one pipe the same way. No SystemC.
#pragma once

#include <cstdint>
#include <vector>

#include "AddressDecoder.h"
#include "DramConfig.h"
#include "DramStats.h"
#include "TimingChecker.h"

namespace grug {

class DramReservation {
public:
    DramReservation(const DramConfig& cfg, bool contention);

    // Completion time of a read of `bytes` at addr issued at nowPs.
    uint64_t reserve(uint64_t addr, uint32_t bytes, uint64_t nowPs);

    // Per channel; queueing and occupancy figures stay zero (there is no queue).
    const DramStats& stats(uint32_t channel) const { return m_stats.at(channel); }
    DramStats stats() const;
    bool contention() const { return m_contention; }

private:
    struct ChannelState {
        TimingChecker checker;
        uint64_t nextRefreshPs = kNeverPs;
    };
    uint64_t reserveFixed(uint32_t bytes, uint64_t nowPs);
    void catchUpRefresh(uint32_t channel, uint64_t t);
    // Books one burst; returns when its data has been transferred.
    uint64_t reserveBurst(TimingChecker& ck, DramStats& st, const DramAddress& a, bool autoPre, uint64_t t);

    DramConfig m_cfg;
    DramTimingPs m_t;
    bool m_contention;
    AddressDecoder m_decoder;
    std::vector<ChannelState> m_channels;
    std::vector<DramStats> m_stats;
    TimingChecker m_fresh;             // an idle, precharged channel
    std::vector<TimingChecker> m_idle; // contention off: scratch channels, reset per request
    uint64_t m_pipeFreePs = 0; // fixed model
};

} // namespace grug
