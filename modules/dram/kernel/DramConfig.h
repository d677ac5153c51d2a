// Parameters of the DRAM model: organisation, device timings (in DRAM clocks),
// controller policies and the fixed-latency alternative. Plain data; presets give
// datasheet-class values, validate() rejects nonsense with the config key at fault.
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>

#include "ConfigSchema.h"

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

    // [dram.power] (ConfigSchema.h).
    template <class V> void describe(V& v)
    {
        v.real("vdd", vdd, 0.1, 10, "Supply voltage VDD (V) of the energy model (docs/ENERGY.md).");
        v.real("idd0", idd0, 0, 1e5, "IDD0 (mA per device): one-bank ACT-PRE current.");
        v.real("idd2n", idd2n, 0, 1e5, "IDD2N (mA per device): precharged standby current.");
        v.real("idd3n", idd3n, 0, 1e5, "IDD3N (mA per device): active standby current.");
        v.real("idd4r", idd4r, 0, 1e5, "IDD4R (mA per device): burst read current.");
        v.real("idd4w", idd4w, 0, 1e5, "IDD4W (mA per device): burst write current (no writes yet).");
        v.real("idd5ab", idd5ab, 0, 1e5, "IDD5AB (mA per device): all-bank refresh current.");
        v.count("devices", devices, 1, 256, "Devices per channel (bus width / device width).");
        v.real("pj_per_byte", pjPerByte, 0, 1e6, "model = fixed: DRAM energy per byte read (pJ).");
    }
};

struct DramConfig {
    DramModelKind model = DramModelKind::Banked;
    uint32_t channels = 4;    // power of two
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
    uint32_t tRfc = 160;
    uint32_t queueDepth = 32; // requests per channel
    DramBacklog backlog = DramBacklog::PerChannel;
    uint64_t fixedLatencyPs = 100000;
    uint64_t fixedBytesPerSecond = 64000000000ull;
    DramPower power;

    // [dram] (ConfigSchema.h): every key but dram.preset and dram.import, which the
    // platform reads first (they set the defaults of the keys below, Config.h).
    template <class V> void describe(V& v)
    {
        v.choice("model", model,
                 Choices<DramModelKind>{{"banked", DramModelKind::Banked}, {"fixed", DramModelKind::Fixed}},
                 "DRAM model: banked (channels, banks, row buffers, timing) or fixed (latency + bandwidth).");
        v.pow2("channels", channels, 1, 64, "Independent channels (addresses interleaved across them).");
        v.pow2("banks", banks, 1, 256, "Banks per channel, each with one row buffer.");
        v.pow2("row_bytes", rowBytes, 64, 1 << 20, "Row (page) size in bytes per channel.");
        v.pow2("burst_bytes", burstBytes, 4, 4096, "Bytes moved by one burst: the access granularity.");
        v.real("clock_mhz", clockMHz, 1, 100000, "DRAM command clock in MHz; every t_* key counts these cycles.");
        describeTimings(v);
        v.text("address_mapping", addressMapping,
               "Address split, DRAMsim3-style: six fields of ch ra bg ba ro co, most significant "
               "first (the default is row:column:bank:channel).");
        v.count("rows", rows, 0, int64_t(1) << 40,
                "Rows per bank, a power of two; 0 = unbounded (then no field with bits may lie above ro in "
                "address_mapping).");
        v.choice("scheduler", scheduler,
                 Choices<DramScheduler>{{"frfcfs", DramScheduler::FrFcfs}, {"fcfs", DramScheduler::Fcfs}},
                 "Request scheduler: first-ready FCFS (row hits first) or plain FCFS.");
        v.choice("page_policy", pagePolicy,
                 Choices<DramPagePolicy>{{"open", DramPagePolicy::Open}, {"closed", DramPagePolicy::Closed}},
                 "Row buffer policy: keep rows open, or precharge after every access.");
        v.flag("refresh", refresh, "Model refresh (all-bank REF every t_refi, blocking for t_rfc).");
        v.count("t_refi", tRefi, 1, 1000000,
                "Refresh interval (tREFI), DRAM cycles; with refresh on, more than t_rfc + t_rp + "
                "max(t_ras, t_burst, t_rtp) + t_rcd.");
        v.count("t_rfc", tRfc, 1, 1000000, "Refresh cycle time (tRFC), DRAM cycles.");
        v.count("queue_depth", queueDepth, 1, 65536, "Request queue entries per channel.");
        v.choice("backlog", backlog,
                 Choices<DramBacklog>{{"per_channel", DramBacklog::PerChannel}, {"shared", DramBacklog::Shared}},
                 "AT: requests waiting for full channel queues: per_channel (each channel admits in "
                 "arrival order; a request waits only behind earlier ones for its channels) or shared "
                 "(one FIFO for all channels, head of line, as DRAMsim3's trace reader).");
        v.scaled("fixed_latency_ns", fixedLatencyPs, 1000.0, 0, 1e6, "model = fixed: latency of every access in ns.");
        v.scaled("fixed_gbps", fixedBytesPerSecond, 1e9, 0.001, 1e6,
                 "model = fixed: total bandwidth in GB/s (1e9 bytes/s).");
        v.table("power", power);
    }
    // The t_* keys of the core timing (in DRAM command clocks) and the bank groups.
    template <class V> void describeTimings(V& v)
    {
        v.count("t_rcd", tRcd, 1, 1000000, "ACT to READ delay (tRCD), DRAM cycles.");
        v.count("t_cl", tCl, 1, 1000000, "READ to first data (CAS latency, tCL), DRAM cycles.");
        v.count("t_rp", tRp, 1, 1000000, "PRECHARGE to ACT delay (tRP), DRAM cycles.");
        v.count("t_ras", tRas, 1, 1000000, "ACT to PRECHARGE minimum (tRAS), DRAM cycles.");
        v.count("t_burst", tBurst, 1, 1000000, "Data-bus cycles of one burst_bytes burst, DRAM cycles.");
        v.pow2("bank_groups", bankGroups, 1, 64,
               "Bank groups per channel (DDR4/GDDR5); banks split evenly among them.");
        v.count("t_ccd_s", tCcdS, 0, 1000000, "READ to READ, any bank (tCCD_S), DRAM cycles; 0 = the burst (t_burst).");
        v.count("t_ccd_l", tCcdL, 0, 1000000, "READ to READ within a bank group (tCCD_L), DRAM cycles; 0 = off.");
        v.count("t_rrd_s", tRrdS, 0, 1000000, "ACT to ACT, any bank (tRRD_S), DRAM cycles; 0 = off.");
        v.count("t_rrd_l", tRrdL, 0, 1000000, "ACT to ACT within a bank group (tRRD_L), DRAM cycles; 0 = off.");
        v.count("t_faw", tFaw, 0, 1000000, "Four-activate window (tFAW): at most 4 ACTs per channel in it; 0 = off.");
        v.count("t_rtp", tRtp, 0, 1000000, "READ to PRECHARGE, same bank (tRTP), DRAM cycles; 0 = the burst.");
    }

    // A rule between two fields that this config breaks: what to say about each side
    // (the config names the side written last, with its origin). other is "" for a
    // rule on one field; every message names the other side with its value.
    struct Conflict {
        std::string key, message;        // e.g. "t_ras", "must be at least dram.t_rcd = 12"
        std::string other, otherMessage; // e.g. "t_rcd", "must not exceed dram.t_ras = 8"
    };
    // The first rule between fields that is broken (the address mapping's included), if any.
    std::optional<Conflict> conflict() const;

    // "gddr3", "gddr6" or "ddr4" (DDR4-3200); anything else is an InputError.
    static DramConfig preset(const std::string& name);
    // Throws InputError naming the dram.* key at fault: the ranges describe() declares,
    // then conflict().
    void validate() const;
    // validate(), for member initialiser lists that must not see a bad config.
    const DramConfig& validated() const
    {
        validate();
        return *this;
    }

    // With refresh on, tRefi must exceed this many clocks (see conflict()).
    uint64_t refreshFloor() const { return uint64_t(tRfc) + tRp + std::max({tRas, tBurst, tRtp}) + tRcd; }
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
