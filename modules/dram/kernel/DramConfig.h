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
// AT: the backlog in front of full channel queues (DramFrontEnd.h).
enum class DramBacklog { PerChannel, Shared };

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
    // Rules between banks (DDR4/GDDR5 style); each is 0 when its key is 0 (off), and
    // the read-to-read and read-to-precharge spacings never go below the burst.
    uint64_t tRdToRd = 0;   // RD -> RD, any bank: max(tBurst, tCCD_S)
    uint64_t tRdToRdBg = 0; // RD -> RD, same bank group: max(tRdToRd, tCCD_L)
    uint64_t tRdToPre = 0;  // RD -> PRE, same bank: max(tBurst, tRTP)
    uint64_t tRrdS = 0;     // ACT -> ACT, any bank
    uint64_t tRrdL = 0;     // ACT -> ACT, same bank group: max(tRRD_S, tRRD_L)
    uint64_t tFaw = 0;      // at most four ACTs in any tFAW window, per channel
};

// IDD currents and voltage of the energy model (DramEnergy.h), per device.
struct DramPower {
    double vdd = 1.2;                         // V
    double idd0 = 60, idd2n = 35, idd3n = 45; // mA, per device
    double idd4r = 170, idd4w = 160, idd5ab = 250;
    uint32_t devices = 4;  // per rank (channel): bus width / device width
    double pjPerByte = 20; // fixed model: energy of a byte read
};

struct DramConfig {
    DramModelKind model = DramModelKind::Banked;
    uint32_t channels = 1;    // power of two
    uint32_t banks = 8;       // per channel, power of two
    uint32_t rowBytes = 2048; // power of two, a multiple of burstBytes
    uint32_t burstBytes = 32; // power of two
    double clockMHz = 1000.0; // command clock; the period is rounded to whole ps
    uint32_t tRcd = 12;
    uint32_t tCl = 12;
    uint32_t tRp = 12;
    uint32_t tRas = 28;
    uint32_t tBurst = 4;
    // DDR4/GDDR5 rules between banks, in clocks; 0 switches a rule off (tCCD_S/L and
    // tRTP then fall back to the burst). Banks split into bankGroups equal groups.
    uint32_t bankGroups = 1; // power of two dividing banks
    uint32_t tCcdS = 0, tCcdL = 0;
    uint32_t tRrdS = 0, tRrdL = 0;
    uint32_t tFaw = 0;
    uint32_t tRtp = 0;
    // DRAMsim3-style address mapping: six two-letter fields, most significant first,
    // from ch (channel), ra (rank: one), bg (bank group), ba (bank in group), ro (row),
    // co (column above the burst). The default is the original split,
    // row:column:bank:channel. rows bounds the row field (0: unbounded, which needs ro
    // above every field that has bits).
    std::string addressMapping = "rarocobgbach";
    uint64_t rows = 0;
    DramScheduler scheduler = DramScheduler::FrFcfs;
    DramPagePolicy pagePolicy = DramPagePolicy::Open;
    bool refresh = false;
    uint32_t tRefi = 7800;
    uint32_t tRfc = 110;
    uint32_t queueDepth = 32; // requests per channel
    DramBacklog backlog = DramBacklog::PerChannel;
    uint64_t fixedLatencyPs = 100000;
    uint64_t fixedBytesPerSecond = 64000000000ull;
    DramPower power;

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
    uint32_t banksPerGroup() const { return banks / bankGroups; }
    uint32_t bankGroupOf(uint32_t bank) const { return bank / banksPerGroup(); }
    DramTimingPs timing() const;
    // One channel streaming bursts back to back: burstBytes per tBurst clocks.
    double channelPeakBytesPerSecond() const;
    double peakBytesPerSecond() const;
};

uint64_t dramPeriodPsFromMHz(double mhz);

} // namespace grug
