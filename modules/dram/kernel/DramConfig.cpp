// DRAM presets and validation.
#include "DramConfig.h"

#include <algorithm>
#include <cmath>

#include "AddressDecoder.h"
#include <sstream>

#include "geometry/Error.h"

namespace grug {

namespace {

bool isPowerOfTwo(uint64_t v)
{
    return v != 0 && (v & (v - 1)) == 0;
}

[[noreturn]] void bad(const std::string& key, const std::string& why)
{
    throw InputError("dram." + key + ": " + why);
}

// Checks every field against the range its describe() declares (the same
// declaration the config schema reads), so a DramConfig built in code obeys the
// config's rules too.
class RangeCheck {
public:
    explicit RangeCheck(std::string prefix = "") : m_prefix(std::move(prefix)) {}
    template <class T> void count(const char* key, const T& v, int64_t min, int64_t max, const char*) const
    {
        if (int64_t(v) < min || int64_t(v) > max) fail(key, v, "must be in " + range(min, max));
    }
    template <class T> void pow2(const char* key, const T& v, uint64_t min, uint64_t max, const char*) const
    {
        if (!isPowerOfTwo(v) || v < min || v > max) fail(key, v, "must be a power of two in " + range(min, max));
    }
    void real(const char* key, double v, double min, double max, const char*) const
    {
        if (!(v >= min && v <= max)) fail(key, v, "must be in " + range(min, max));
    }
    void scaled(const char* key, uint64_t v, double scale, double min, double max, const char* doc) const
    {
        real(key, double(v) / scale, min, max, doc);
    }
    void flag(const char*, bool, const char*) const {}
    void text(const char*, const std::string&, const char*) const {}
    template <class T> void choice(const char* key, const T& v, Choices<T> options, const char*) const
    {
        for (const auto& o : options)
            if (o.second == v) return;
        bad(m_prefix + key, "is not one of its choices");
    }
    template <class S> void table(const char* name, S& sub) const
    {
        RangeCheck inner(m_prefix + name + ".");
        sub.describe(inner);
    }

private:
    template <class A, class B> static std::string range(A min, B max)
    {
        std::ostringstream os;
        os << min << ".." << max;
        return os.str();
    }
    template <class T> [[noreturn]] void fail(const char* key, const T& v, const std::string& why) const
    {
        std::ostringstream os;
        os << why << " (got " << v << ")";
        bad(m_prefix + key, os.str());
    }
    std::string m_prefix;
};

// The fixed model's defaults stand in for the banked device: an unloaded access
// (ACT + RD) and the whole device's peak bandwidth.
void deriveFixedDefaults(DramConfig& c)
{
    c.fixedLatencyPs = uint64_t(c.tRcd + c.tCl) * c.clockPs();
    c.fixedBytesPerSecond = uint64_t(std::llround(c.peakBytesPerSecond()));
}

} // namespace

uint64_t dramPeriodPsFromMHz(double mhz)
{
    if (!(mhz > 0.0) || !std::isfinite(mhz)) bad("clock_mhz", "must be a positive frequency");
    const double ps = 1.0e6 / mhz;
    if (ps < 1.0) bad("clock_mhz", "period below 1 ps");
    return uint64_t(std::llround(ps));
}

DramConfig DramConfig::preset(const std::string& name)
{
    DramConfig c;
    c.model = DramModelKind::Banked;
    c.scheduler = DramScheduler::FrFcfs;
    c.pagePolicy = DramPagePolicy::Open;
    c.refresh = true;
    c.queueDepth = 32;
    // Datasheet-class values, approximate: enough to put each generation's latency,
    // bandwidth and power in the right place, not to model a particular part. The
    // config's dram.preset takes its defaults from here (ParamsDram.cpp).
    if (name == "gddr3") {
        // GTX 280 class: 8 x 64-bit channels (two x32 devices each) at 1100 MHz
        // (2200 MT/s): a 32 B burst (BL4) in 2 clocks, 17.6 GB/s each, 141 GB/s in all.
        c.channels = 8;
        c.banks = 8;
        c.rowBytes = 2048;
        c.burstBytes = 32;
        c.clockMHz = 1100.0;
        c.tRcd = 12, c.tCl = 12, c.tRp = 12, c.tRas = 28, c.tBurst = 2;
        c.tRefi = 8580; // 7.8 us
        c.tRfc = 99;    // 90 ns
        // 512 Mb GDDR3 x32 at 1.1 GHz, datasheet class (rounded, not one part).
        c.power.vdd = 1.8;
        c.power.idd0 = 190, c.power.idd2n = 90, c.power.idd3n = 120;
        c.power.idd4r = 480, c.power.idd4w = 450, c.power.idd5ab = 260;
        c.power.devices = 2;
    } else if (name == "gddr6") {
        // 1750 MHz CK, 14 Gb/s per pin; a x16 channel moves a 32 B BL16 burst in 2 clocks
        // (28 GB/s). 16 channels (eight x32 devices, a 256-bit bus, RTX 2080 class) =
        // 448 GB/s; 12-channel 384-bit parts exist, but channels are a power of two here.
        c.channels = 16;
        c.banks = 16;
        c.rowBytes = 2048;
        c.burstBytes = 32;
        c.clockMHz = 1750.0;
        c.tRcd = 24, c.tCl = 24, c.tRp = 24, c.tRas = 54, c.tBurst = 2;
        c.tRefi = 3325; // 1.9 us
        c.tRfc = 210;   // 120 ns
        // 8 Gb GDDR6 at 14 Gb/s, datasheet class: a channel is half of a x32 device,
        // so each figure is a device's half.
        c.power.vdd = 1.35;
        c.power.idd0 = 110, c.power.idd2n = 45, c.power.idd3n = 60;
        c.power.idd4r = 400, c.power.idd4w = 380, c.power.idd5ab = 160;
        c.power.devices = 1;
    } else if (name == "ddr4") {
        // DDR4-3200 22-22-22, x64 channel of x8 chips (8 KiB row), BL8: 64 B in 4 clocks.
        // Bank groups are not modelled (tCCD_L = tCCD_S = tBurst).
        c.channels = 2;
        c.banks = 16;
        c.rowBytes = 8192;
        c.burstBytes = 64;
        c.clockMHz = 1600.0;
        c.tRcd = 22, c.tCl = 22, c.tRp = 22, c.tRas = 52, c.tBurst = 4;
        c.tRefi = 12480; // 7.8 us
        c.tRfc = 560;    // 350 ns (8 Gb)
        // 8 Gb DDR4-3200 x8, datasheet class: eight x8 devices per 64-bit channel.
        c.power.vdd = 1.2;
        c.power.idd0 = 55, c.power.idd2n = 34, c.power.idd3n = 46;
        c.power.idd4r = 150, c.power.idd4w = 140, c.power.idd5ab = 250;
        c.power.devices = 8;
    } else {
        throw InputError("dram.preset: unknown preset '" + name + "' (expected gddr3, gddr6 or ddr4)");
    }
    deriveFixedDefaults(c);
    return c;
}

std::optional<DramConfig::Conflict> DramConfig::conflict() const
{
    const auto n = [](uint64_t v) { return std::to_string(v); };
    if (burstBytes > rowBytes)
        return Conflict{"burst_bytes", "must not exceed dram.row_bytes = " + n(rowBytes), "row_bytes",
                        "must be at least dram.burst_bytes = " + n(burstBytes)};
    if (tRas < tRcd)
        return Conflict{"t_ras", "must be at least dram.t_rcd = " + n(tRcd), "t_rcd",
                        "must not exceed dram.t_ras = " + n(tRas)};
    if (bankGroups > banks)
        return Conflict{"bank_groups", "must not exceed dram.banks = " + n(banks), "banks",
                        "must be at least dram.bank_groups = " + n(bankGroups)};
    if (rows != 0 && !isPowerOfTwo(rows)) return Conflict{"rows", "must be 0 or a power of two", "", ""};
    if (const auto p = addressMappingProblem(*this)) return Conflict{"address_mapping", p->message, "", ""};
    // Between two refreshes a row must open, be read and close: a due refresh closes
    // the open rows (PRE no earlier than tRAS after the ACT and tRdToPre after a RD,
    // then tRP) and blocks the banks for tRFC, so a refresh may end up to
    // max(tRAS, tRdToPre) + tRP + tRFC after it fell due. With less than tRCD left
    // before the next one, an ACT issued just before it never reaches its RD: AT
    // opened and closed the same row forever (t_refi = 200 on the default device).
    if (refresh && tRefi <= refreshFloor()) {
        const std::string parts = n(tRp) + " + " + n(std::max({tRas, tBurst, tRtp})) + " + " + n(tRcd);
        return Conflict{"t_rfc",
                        "must be less than dram.t_refi - dram.t_rp - max(dram.t_ras, dram.t_burst, dram.t_rtp) - "
                        "dram.t_rcd = " +
                            n(tRefi) + " - (" + parts +
                            ") when refresh is on (a row must open, be read and close "
                            "between two refreshes)",
                        "t_refi",
                        "must be greater than dram.t_rfc + dram.t_rp + max(dram.t_ras, dram.t_burst, dram.t_rtp) + "
                        "dram.t_rcd = " +
                            n(tRfc) + " + " + parts +
                            " when refresh is on (a row must open, be read and close between two refreshes)"};
    }
    return std::nullopt;
}

void DramConfig::validate() const
{
    RangeCheck check;
    DramConfig self = *this; // describe() is the visitors' one entry; a RangeCheck only reads
    self.describe(check);
    (void)dramPeriodPsFromMHz(clockMHz);
    if (const auto k = conflict()) bad(k->key, k->message);
}

uint64_t DramConfig::clockPs() const
{
    return dramPeriodPsFromMHz(clockMHz);
}

DramTimingPs DramConfig::timing() const
{
    const uint64_t ck = clockPs();
    DramTimingPs t;
    t.tCk = ck;
    t.tRcd = tRcd * ck;
    t.tCl = tCl * ck;
    t.tRp = tRp * ck;
    t.tRas = tRas * ck;
    t.tBurst = tBurst * ck;
    t.tRefi = tRefi * ck;
    t.tRfc = tRfc * ck;
    t.tRdToRd = std::max(tBurst, tCcdS) * ck;
    t.tRdToRdBg = std::max({tBurst, tCcdS, tCcdL}) * ck;
    t.tRdToPre = std::max(tBurst, tRtp) * ck;
    t.tRrdS = tRrdS * ck;
    t.tRrdL = std::max(tRrdS, tRrdL) * ck;
    t.tFaw = tFaw * ck;
    return t;
}

double DramConfig::channelPeakBytesPerSecond() const
{
    return double(burstBytes) * 1.0e12 / double(uint64_t(tBurst) * clockPs());
}

double DramConfig::peakBytesPerSecond() const
{
    if (model == DramModelKind::Fixed) return double(fixedBytesPerSecond);
    return double(channels) * channelPeakBytesPerSecond();
}

} // namespace grug
