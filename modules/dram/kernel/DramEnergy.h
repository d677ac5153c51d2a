// DRAM energy by the IDD method of DRAMPower and DRAMsim3 (Micron TN-41-01): from
// command counts and state residency, per channel (one rank of `devices` chips):
//   activate (ACT + PRE pair) = VDD (IDD0 tRC - (IDD3N tRAS + IDD2N tRP)) devices
//   read burst                = VDD (IDD4R - IDD3N) tBurst devices
//   refresh                   = VDD (IDD5AB - IDD3N) tRFC devices
//   active standby            = VDD IDD3N (time with a bank open or refreshing) devices
//   precharged standby        = VDD IDD2N (the rest of the time) devices
// with tRC = tRAS + tRP. mA x V x ns = pJ (DRAMsim3 reports mA x V x cycles; its
// figures times tCK in ns are these). The fixed-latency model has no rows: its energy
// is bytes x pjPerByte. docs/ENERGY.md gives the sources. No SystemC.
#pragma once

#include <cstdint>

#include "DramConfig.h"

namespace grug {

struct DramActivity {
    uint64_t activates = 0, readBursts = 0, refreshes = 0;
    uint64_t activePs = 0, prechargedPs = 0; // residency
};

struct DramEnergyPj {
    double activate = 0, read = 0, refresh = 0, activeStandby = 0, prechargedStandby = 0;
    double total() const { return activate + read + refresh + activeStandby + prechargedStandby; }
    DramEnergyPj& operator+=(const DramEnergyPj& o)
    {
        activate += o.activate, read += o.read, refresh += o.refresh;
        activeStandby += o.activeStandby, prechargedStandby += o.prechargedStandby;
        return *this;
    }
};

// One channel's energy (banked model).
DramEnergyPj dramEnergy(const DramPower& p, const DramConfig& cfg, const DramActivity& a);
// Per event, pJ: what dramEnergy multiplies the counts by.
double dramActivatePj(const DramPower& p, const DramConfig& cfg);
double dramReadBurstPj(const DramPower& p, const DramConfig& cfg);
double dramRefreshPj(const DramPower& p, const DramConfig& cfg);

} // namespace grug
