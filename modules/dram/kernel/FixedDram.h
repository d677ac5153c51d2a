// The fixed DRAM model: every request costs fixedLatencyPs plus its bytes'
// serialisation at fixedBytesPerSecond on one shared pipe, served FIFO in
// arrival order. finish = max(arrival, pipe free) + bytes / bandwidth + latency.
// Same event-as-data API as DramChannel. No SystemC.
#pragma once

#include <cstdint>
#include <vector>

#include "DramConfig.h"
#include "DramStats.h"
#include "DramTypes.h"

namespace grug {

// bytes at bytesPerSecond in whole picoseconds, rounded up, so back-to-back
// requests never beat the bandwidth.
uint64_t fixedSerialisationPs(uint64_t bytesPerSecond, uint32_t bytes);

class FixedDram {
public:
    explicit FixedDram(const DramConfig& cfg);

    bool canAccept() const { return m_waiting.size() < m_cfg.queueDepth; }
    void enqueue(const DramRequest& r);
    uint64_t nextEventPs() const;
    void advanceTo(uint64_t nowPs, std::vector<DramCompletion>& done);

    uint64_t serialisationPs(uint32_t bytes) const { return fixedSerialisationPs(m_cfg.fixedBytesPerSecond, bytes); }
    const DramStats& stats() const { return m_stats; }

private:
    struct Waiting {
        DramRequest req;
        uint64_t seq = 0;
    };
    struct InFlight {
        DramCompletion done;
        uint64_t seq = 0;
    };
    uint64_t nextStartPs() const;

    DramConfig m_cfg;
    std::vector<Waiting> m_waiting; // in (arrival, enqueue) order
    std::vector<InFlight> m_inFlight;
    uint64_t m_pipeFreePs = 0;
    uint64_t m_nowPs = 0;
    uint64_t m_nextSeq = 0;
    DramStats m_stats;
};

} // namespace grug
