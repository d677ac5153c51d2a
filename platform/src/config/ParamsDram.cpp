// The [dram] table and its device presets. A preset fills the organisation and
// timing keys as if they were written where `dram.preset` is (see Config.h for
// the layering); configs/README.md says where each number comes from.
#include "Params.h"

#include <charconv>
#include <filesystem>

#include "AddressDecoder.h"
#include "DramConfig.h"
#include "Dramsim3Ini.h"
#include "Config.h"
#include "geometry/Error.h"

namespace grug {

namespace fs = std::filesystem;

namespace {

using Preset = std::vector<std::pair<std::string, std::string>>;

std::string number(double v)
{
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v); // shortest text that reads back as v
    return std::string(buf, r.ptr);
}

// The defaults a preset writes: DramConfig::preset's organisation, timing and power
// (one table, in the DRAM kernel), as config values.
Preset presetValues(const std::string& name)
{
    if (name.empty()) return {};
    const DramConfig d = DramConfig::preset(name);
    const DramPower& w = d.power;
    return {
        {"dram.clock_mhz", number(d.clockMHz)},
        {"dram.channels", std::to_string(d.channels)},
        {"dram.banks", std::to_string(d.banks)},
        {"dram.row_bytes", std::to_string(d.rowBytes)},
        {"dram.burst_bytes", std::to_string(d.burstBytes)},
        {"dram.t_rcd", std::to_string(d.tRcd)},
        {"dram.t_cl", std::to_string(d.tCl)},
        {"dram.t_rp", std::to_string(d.tRp)},
        {"dram.t_ras", std::to_string(d.tRas)},
        {"dram.t_burst", std::to_string(d.tBurst)},
        {"dram.t_refi", std::to_string(d.tRefi)},
        {"dram.t_rfc", std::to_string(d.tRfc)},
        {"dram.power.vdd", number(w.vdd)},
        {"dram.power.idd0", number(w.idd0)},
        {"dram.power.idd2n", number(w.idd2n)},
        {"dram.power.idd3n", number(w.idd3n)},
        {"dram.power.idd4r", number(w.idd4r)},
        {"dram.power.idd4w", number(w.idd4w)},
        {"dram.power.idd5ab", number(w.idd5ab)},
        {"dram.power.devices", std::to_string(w.devices)},
    };
}

uint32_t clocks(Config& c, const std::string& key, int def, int64_t min, const char* doc)
{
    return uint32_t(c.getInt(key, def, min, 1000000, doc));
}

// dram.import: a DRAMsim3 device file read as a preset written where the key is. A
// relative path resolves against the config file that names it (the working folder
// for --set).
void applyImport(Config& c, DramParams& p)
{
    p.importPath = c.getString("dram.import", "",
                               "DRAMsim3 device file (.ini) read as a preset written here: keys written beside it "
                               "or later override it; \"\" = none. Relative to the file naming it.");
    if (p.importPath.empty()) return;
    fs::path path(p.importPath);
    const std::string origin = c.origin("dram.import");
    if (path.is_relative() && origin != "--set" && origin != "default" && origin.rfind(':') != std::string::npos)
        path = fs::path(origin.substr(0, origin.rfind(':'))).parent_path() / path;
    Dramsim3Import imp;
    try {
        imp = importDramsim3Ini(path.string());
    } catch (const InputError& e) {
        c.fail("dram.import", e.what());
    }
    p.importProtocol = imp.protocol;
    p.importPower = imp.power;
    // Whichever of dram.import and dram.preset is written later wins; in one file, the import.
    c.applyPreset("dram.import", imp.values);
    if (!imp.unhonoured.empty()) {
        std::string w = "dram.import: " + path.string() + ": " + std::to_string(imp.unhonoured.size()) +
                        " settings the model does not honour: ";
        for (size_t i = 0; i < imp.unhonoured.size(); ++i) w += (i ? "; " : "") + imp.unhonoured[i];
        p.warnings.push_back(w);
    }
}

// The t_* keys of the core timing (in DRAM command clocks).
void readDramTimings(Config& c, DramParams& p)
{
    p.tRcd = clocks(c, "dram.t_rcd", 12, 1, "ACT to READ delay (tRCD), DRAM cycles.");
    p.tCl = clocks(c, "dram.t_cl", 12, 1, "READ to first data (CAS latency, tCL), DRAM cycles.");
    p.tRp = clocks(c, "dram.t_rp", 12, 1, "PRECHARGE to ACT delay (tRP), DRAM cycles.");
    p.tRas = clocks(c, "dram.t_ras", 28, 1, "ACT to PRECHARGE minimum (tRAS), DRAM cycles.");
    p.tBurst = clocks(c, "dram.t_burst", 4, 1, "Data-bus cycles of one burst_bytes burst, DRAM cycles.");
    p.bankGroups = uint32_t(c.getPow2("dram.bank_groups", 1, 1, 64,
                                      "Bank groups per channel (DDR4/GDDR5); banks split evenly among them."));
    p.tCcdS = clocks(c, "dram.t_ccd_s", 0, 0, "READ to READ, any bank (tCCD_S), DRAM cycles; 0 = the burst (t_burst).");
    p.tCcdL = clocks(c, "dram.t_ccd_l", 0, 0, "READ to READ within a bank group (tCCD_L), DRAM cycles; 0 = off.");
    p.tRrdS = clocks(c, "dram.t_rrd_s", 0, 0, "ACT to ACT, any bank (tRRD_S), DRAM cycles; 0 = off.");
    p.tRrdL = clocks(c, "dram.t_rrd_l", 0, 0, "ACT to ACT within a bank group (tRRD_L), DRAM cycles; 0 = off.");
    p.tFaw = clocks(c, "dram.t_faw", 0, 0, "Four-activate window (tFAW): at most 4 ACTs per channel in it; 0 = off.");
    p.tRtp = clocks(c, "dram.t_rtp", 0, 0, "READ to PRECHARGE, same bank (tRTP), DRAM cycles; 0 = the burst.");
}

// dram.power.*: the energy model's currents and voltage.
void readDramPower(Config& c, DramPower& w)
{
    w.vdd = c.getDouble("dram.power.vdd", 1.2, 0.1, 10, "Supply voltage VDD (V) of the energy model (docs/ENERGY.md).");
    w.idd0 = c.getDouble("dram.power.idd0", 60, 0, 1e5, "IDD0 (mA per device): one-bank ACT-PRE current.");
    w.idd2n = c.getDouble("dram.power.idd2n", 35, 0, 1e5, "IDD2N (mA per device): precharged standby current.");
    w.idd3n = c.getDouble("dram.power.idd3n", 45, 0, 1e5, "IDD3N (mA per device): active standby current.");
    w.idd4r = c.getDouble("dram.power.idd4r", 170, 0, 1e5, "IDD4R (mA per device): burst read current.");
    w.idd4w =
        c.getDouble("dram.power.idd4w", 160, 0, 1e5, "IDD4W (mA per device): burst write current (no writes yet).");
    w.idd5ab = c.getDouble("dram.power.idd5ab", 250, 0, 1e5, "IDD5AB (mA per device): all-bank refresh current.");
    w.devices = uint32_t(c.getInt("dram.power.devices", 4, 1, 256, "Devices per channel (bus width / device width)."));
    w.pjPerByte = c.getDouble("dram.power.pj_per_byte", 20, 0, 1e6, "model = fixed: DRAM energy per byte read (pJ).");
}

// The rules between DRAM keys.
void checkDram(Config& c, const DramParams& p)
{
    // Each contradiction names the key written last (Config::later), with the other's value.
    if (p.burstBytes > p.rowBytes) {
        if (c.later("dram.burst_bytes", "dram.row_bytes") == "dram.row_bytes")
            c.fail("dram.row_bytes", "must be at least dram.burst_bytes = " + std::to_string(p.burstBytes));
        c.fail("dram.burst_bytes", "must not exceed dram.row_bytes = " + std::to_string(p.rowBytes));
    }
    if (p.tRas < p.tRcd) {
        if (c.later("dram.t_ras", "dram.t_rcd") == "dram.t_rcd")
            c.fail("dram.t_rcd", "must not exceed dram.t_ras = " + std::to_string(p.tRas));
        c.fail("dram.t_ras", "must be at least dram.t_rcd = " + std::to_string(p.tRcd));
    }
    if (p.bankGroups > p.banks) {
        if (c.later("dram.bank_groups", "dram.banks") == "dram.banks")
            c.fail("dram.banks", "must be at least dram.bank_groups = " + std::to_string(p.bankGroups));
        c.fail("dram.bank_groups", "must not exceed dram.banks = " + std::to_string(p.banks));
    }
    if (p.rows != 0 && (p.rows & (p.rows - 1)) != 0) c.fail("dram.rows", "must be 0 or a power of two");
    {
        try {
            validateAddressMapping(p);
        } catch (const InputError& e) {
            // "dram.key: message (got VALUE)": fail() adds the origin and the value itself.
            const std::string what = e.what(), key = what.substr(0, what.find(':'));
            std::string message = what.substr(what.find(':') + 2);
            message = message.substr(0, message.rfind(" (got "));
            c.fail(key, message);
        }
    }
    // The DRAM model's own rule: a refresh interval must leave room for closing the
    // banks (tRP) and the refresh itself (tRFC).
    if (p.refresh && p.tRefi <= p.tRfc + p.tRp) {
        const std::string both = std::to_string(p.tRfc) + " + dram.t_rp = " + std::to_string(p.tRp);
        if (c.later("dram.t_rfc", "dram.t_refi") == "dram.t_refi")
            c.fail("dram.t_refi", "must be greater than dram.t_rfc = " + both + " when refresh is on");
        c.fail("dram.t_rfc", "must be less than dram.t_refi - dram.t_rp = " + std::to_string(p.tRefi) + " - " +
                                 std::to_string(p.tRp) + " when refresh is on");
    }
}

} // namespace

DramParams DramParams::fromConfig(Config& c)
{
    DramParams p;
    applyImport(c, p);
    p.model = DramModelKind(
        c.getChoice("dram.model", "banked", {"banked", "fixed"},
                    "DRAM model: banked (channels, banks, row buffers, timing) or fixed (latency + bandwidth)."));
    p.preset = c.getEnum("dram.preset", "", {"", "gddr3", "gddr6", "ddr4"},
                         "Device preset: sets the defaults of clock_mhz, channels, banks, row_bytes, burst_bytes and "
                         "the t_* keys; keys written beside it or later override it.");
    c.applyPreset("dram.preset", presetValues(p.preset));
    p.channels =
        uint32_t(c.getPow2("dram.channels", 4, 1, 64, "Independent channels (addresses interleaved across them)."));
    p.banks = uint32_t(c.getPow2("dram.banks", 8, 1, 256, "Banks per channel, each with one row buffer."));
    p.rowBytes = uint32_t(c.getPow2("dram.row_bytes", 2048, 64, 1 << 20, "Row (page) size in bytes per channel."));
    p.burstBytes =
        uint32_t(c.getPow2("dram.burst_bytes", 32, 4, 4096, "Bytes moved by one burst: the access granularity."));
    p.clockMHz =
        c.getDouble("dram.clock_mhz", 1000, 1, 100000, "DRAM command clock in MHz; every t_* key counts these cycles.");
    readDramTimings(c, p);
    p.addressMapping = c.getString("dram.address_mapping", "rarocobgbach",
                                   "Address split, DRAMsim3-style: six fields of ch ra bg ba ro co, most significant "
                                   "first (the default is row:column:bank:channel).");
    p.rows = uint64_t(c.getInt(
        "dram.rows", 0, 0, int64_t(1) << 40,
        "Rows per bank, a power of two; 0 = unbounded (then no field with bits may lie above ro in address_mapping)."));
    p.scheduler = DramScheduler(c.getChoice("dram.scheduler", "frfcfs", {"frfcfs", "fcfs"},
                                            "Request scheduler: first-ready FCFS (row hits first) or plain FCFS."));
    p.pagePolicy = DramPagePolicy(c.getChoice("dram.page_policy", "open", {"open", "closed"},
                                              "Row buffer policy: keep rows open, or precharge after every access."));
    p.refresh = c.getBool("dram.refresh", false, "Model refresh (all-bank REF every t_refi, blocking for t_rfc).");
    p.tRefi = clocks(c, "dram.t_refi", 7800, 1, "Refresh interval (tREFI), DRAM cycles.");
    p.tRfc = clocks(c, "dram.t_rfc", 160, 1, "Refresh cycle time (tRFC), DRAM cycles.");
    p.queueDepth = uint32_t(c.getInt("dram.queue_depth", 32, 1, 65536, "Request queue entries per channel."));
    p.backlog =
        DramBacklog(c.getChoice("dram.backlog", "per_channel", {"per_channel", "shared"},
                                "AT: requests waiting for full channel queues: per_channel (each channel admits in "
                                "arrival order; a request waits only behind earlier ones for its channels) or shared "
                                "(one FIFO for all channels, head of line, as DRAMsim3's trace reader)."));
    const double latencyNs =
        c.getDouble("dram.fixed_latency_ns", 100, 0, 1e6, "model = fixed: latency of every access in ns.");
    const double gbps =
        c.getDouble("dram.fixed_gbps", 64, 0.001, 1e6, "model = fixed: total bandwidth in GB/s (1e9 bytes/s).");
    p.fixedLatencyPs = uint64_t(latencyNs * 1000.0 + 0.5);
    p.fixedBytesPerSecond = uint64_t(gbps * 1e9);
    readDramPower(c, p.power);
    checkDram(c, p);
    return p;
}

DramConfig DramParams::toConfig() const
{
    return static_cast<const DramConfig&>(*this).validated();
}

} // namespace grug
