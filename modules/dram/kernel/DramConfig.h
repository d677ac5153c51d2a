// Parameters of the DRAM model: organisation, device timings (in DRAM clocks),
// controller policies and the fixed-latency alternative. Plain data; presets give
// datasheet-class values, validate() rejects nonsense with the config key at fault.
#pragma once

#include <cstdint>
#include <string>

namespace grug {

enum class DramModelKind { Banked, Fixed };
enum class DramScheduler { FrFcfs, Fcfs };
enum class DramPagePolicy { Open, Closed };

// Device timings converted once to picoseconds; every model works in these.
struct DramTimingPs {
    uint64_t tCk = 0;
    uint64_t tRcd = 0;   // ACT -> RD, same bank
    uint64_t tCl = 0;    // RD -> first data beat
    uint64_t tRp = 0;    // PRE -> ACT, same bank
    uint64_t tRas = 0;   // ACT -> PRE, same bank
    uint64_t tBurst = 0; // data-bus occupancy of one burst; also RD -> RD and RD -> PRE
    uint64_t tRefi = 0;  // refresh interval, per channel
    uint64_t tRfc = 0;   // all-bank refresh duration
};

struct DramConfig {
    DramModelKind model = DramModelKind::Banked;
    uint32_t channels = 1;       // power of two
    uint32_t banks = 8;          // per channel, power of two
    uint32_t rowBytes = 2048;    // power of two, a multiple of burstBytes
    uint32_t burstBytes = 32;    // power of two
    double clockMHz = 1000.0;    // command clock; the period is rounded to whole ps
    uint32_t tRcd = 12;
    uint32_t tCl = 12;
    uint32_t tRp = 12;
    uint32_t tRas = 28;
    uint32_t tBurst = 4;
    DramScheduler scheduler = DramScheduler::FrFcfs;
    DramPagePolicy pagePolicy = DramPagePolicy::Open;
    bool refresh = false;
    uint32_t tRefi = 7800;
    uint32_t tRfc = 110;
    uint32_t queueDepth = 32;    // requests per channel
    uint64_t fixedLatencyPs = 100000;
    uint64_t fixedBytesPerSecond = 64000000000ull;

    // "gddr3", "gddr6" or "ddr4" (DDR4-3200); anything else is an InputError.
    static DramConfig preset(const std::string& name);
    // Throws InputError naming the dram.* key at fault.
    void validate() const;
    // validate(), for member initialiser lists that must not see a bad config.
    const DramConfig& validated() const
    {
        validate();
        return *this;
    }

    uint64_t clockPs() const;
    DramTimingPs timing() const;
    // One channel streaming bursts back to back: burstBytes per tBurst clocks.
    double channelPeakBytesPerSecond() const;
    double peakBytesPerSecond() const;
};

uint64_t dramPeriodPsFromMHz(double mhz);

} // namespace grug
