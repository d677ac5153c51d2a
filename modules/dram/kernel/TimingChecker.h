// The timing checker of one channel, in DRAMSys's spirit: for a command and a
// bank it answers the earliest time the command satisfies every constraint
// (timeToSatisfyConstraints), and insert() records an issued command. Bank-local
// rules live in BankState; here are the shared resources:
//   - the command bus: one command per clock (optional: the loosely-timed
//     reservation model books resources out of time order and leaves it off);
//   - the data bus: bursts back to back, so RD -> RD >= tBurst (tCL is the same
//     for every read, hence data never overlaps), and >= tCCD_S between any reads,
//     >= tCCD_L within a bank group;
//   - activates: ACT -> ACT >= tRRD_S between any banks, >= tRRD_L within a bank
//     group, and at most four ACTs in any tFAW window;
//   - all-bank refresh: PREA closes every bank, REF needs all banks precharged
//     (tRP) and blocks ACT for tRFC.
#pragma once

#include <cstdint>
#include <vector>

#include "BankState.h"
#include "Clock.h"
#include "DramConfig.h"
#include "DramTypes.h"

namespace grug {

class TimingChecker {
public:
    TimingChecker(const DramConfig& cfg, bool commandBus);

    // Never earlier than notBefore; bank is ignored for PreAll and Ref.
    uint64_t earliest(DramCommand cmd, uint32_t bank, uint64_t notBefore) const;
    void insert(DramCommand cmd, uint32_t bank, uint64_t t, uint64_t row = 0, bool autoPrecharge = false);

    const BankState& bank(uint32_t b) const { return m_banks[b]; }
    uint32_t bankCount() const { return uint32_t(m_banks.size()); }
    bool anyOpen() const;
    uint64_t refreshUntil() const { return m_refreshUntil; }
    uint64_t commandBusFree() const { return m_cmdBusFree; }
    const DramTimingPs& timing() const { return m_t; }
    uint64_t alignUp(uint64_t ps) const { return clockEdgeAtOrAfter(ps, m_t.tCk); }

private:
    DramTimingPs m_t;
    bool m_commandBus;
    std::vector<BankState> m_banks;
    uint64_t m_cmdBusFree = 0;
    uint64_t m_rdBusFree = 0;
    uint64_t m_refreshUntil = 0;
    uint32_t m_banksPerGroup = 1;
    // Rules between banks (each off when its time is 0; see DramTimingPs).
    uint64_t m_actFree = 0;                // tRRD_S after the last ACT
    std::vector<uint64_t> m_actGroupFree;  // tRRD_L after the group's last ACT
    std::vector<uint64_t> m_rdGroupFree;   // tCCD_L after the group's last RD
    uint64_t m_lastActs[4] = {0, 0, 0, 0}; // ring of the last four ACTs (tFAW)
    uint64_t m_actCount = 0;
};

} // namespace grug
