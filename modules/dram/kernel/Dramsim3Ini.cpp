// DRAMsim3 device files (.ini): an INI reader that keeps line numbers, and the
// translation of a device into grugsim's dram.* keys (see Dramsim3Ini.h).
#include "Dramsim3Ini.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

#include "geometry/Error.h"

namespace grug {

namespace {

std::string lower(std::string s)
{
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

std::string trim(const std::string& s)
{
    const char* ws = " \t\r\f\v";
    const size_t b = s.find_first_not_of(ws);
    if (b == std::string::npos) return "";
    return s.substr(b, s.find_last_not_of(ws) - b + 1);
}

bool isPowerOfTwo(uint64_t v)
{
    return v != 0 && (v & (v - 1)) == 0;
}

// The whole text is a finite number (strtod's syntax).
std::optional<double> parseReal(const std::string& s)
{
    if (s.empty()) return std::nullopt;
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end != s.c_str() + s.size() || !std::isfinite(v)) return std::nullopt;
    return v;
}

const std::vector<std::string> kProtocols = {"DDR3",  "DDR4",   "GDDR5",  "GDDR5X", "GDDR6",
                                             "LPDDR", "LPDDR3", "LPDDR4", "HBM",    "HBM2"};

bool isGddr(const std::string& p)
{
    return p == "GDDR5" || p == "GDDR5X" || p == "GDDR6";
}
bool isHbm(const std::string& p)
{
    return p == "HBM" || p == "HBM2";
}

// Data beats per command clock in DRAMsim3's burst_cycle rule (configuration.cc).
uint32_t beatsPerClock(const std::string& p)
{
    if (p == "GDDR5") return 4;
    if (p == "GDDR5X") return 8;
    if (p == "GDDR6") return 16;
    return 2;
}

// Why a key DRAMsim3 knows is not honoured; a null key covers the whole section.
struct Reason {
    const char* section;
    const char* key;
    const char* why;
};

const char* const kWrites = "writes are not modelled";
const char* const kPowerDown = "power-down and self-refresh are not modelled";

const Reason kReasons[] = {
    {"dram_structure", "num_dies", "stacked dies: DRAMsim3 uses them for HMC and its thermal model only"},
    {"dram_structure", "hbm_dual_cmd", "HBM's separate row and column command buses are not modelled"},
    {"timing", "cwl", kWrites},
    {"timing", "twtr_s", kWrites},
    {"timing", "twtr_l", kWrites},
    {"timing", "twr", kWrites},
    {"timing", "twr2", kWrites},
    {"timing", "twpre", kWrites},
    {"timing", "trcdwr", kWrites},
    {"timing", "trtrs", "rank-to-rank switching; the model has one rank per channel"},
    {"timing", "trpre", "the read preamble is not modelled"},
    {"timing", "trfc2", "fine-granularity refresh is not modelled; the model refreshes with tRFC"},
    {"timing", "trfc4", "fine-granularity refresh is not modelled; the model refreshes with tRFC"},
    {"timing", "tcke", kPowerDown},
    {"timing", "tckesr", kPowerDown},
    {"timing", "txs", kPowerDown},
    {"timing", "txp", kPowerDown},
    {"timing", "trfcb", "per-bank refresh is not modelled"},
    {"timing", "trefib", "per-bank refresh is not modelled"},
    {"timing", "tppd", "PRE-to-PRE spacing is not modelled"},
    {"timing", "t32aw", "the 32-activate window is not modelled"},
    {"timing", "ideal_memory_latency", "used by DRAMsim3's ideal-memory mode only"},
    {"system", "queue_structure", "the model has one request queue per channel"},
    {"system", "cmd_queue_size", "the model has no separate command queue"},
    {"system", "unified_queue", "the model has one request queue per channel"},
    {"system", "write_buf_size", kWrites},
    {"system", "enable_self_refresh", kPowerDown},
    {"system", "sref_threshold", kPowerDown},
    {"system", "aggressive_precharging_enabled", "the model closes rows by dram.page_policy only"},
    {"system", "mega_tick", "a DRAMsim3 simulation-speed setting"},
    {"power", "vpp", "the VPP rail is not in the energy model (VDD only)"},
    {"power", "ipp0", "the VPP rail is not in the energy model (VDD only)"},
    {"power", nullptr, "power-down and self-refresh currents are not in the energy model"},
    {"other", nullptr, "a DRAMsim3 output setting"},
    {"thermal", nullptr, "DRAMsim3's thermal model is not modelled"},
    {"hmc", nullptr, "HMC is not supported"},
};

std::string reasonFor(const std::string& section, const std::string& key)
{
    const std::string s = lower(section), k = lower(key);
    for (const Reason& r : kReasons)
        if (s == r.section && (!r.key || k == r.key)) return r.why;
    return "not a DRAMsim3 setting this reader knows; ignored";
}

// One `key = value` line of the file.
struct IniEntry {
    std::string section; // as written
    std::string key;     // as written
    std::string value;   // trimmed, comment removed
    int line = 0;
    bool used = false;  // translated, or given a reason
    std::string reason; // set: listed as unhonoured
};

// `[section]`, `key = value`, comments from ';' or '#' to the end of the line.
// Sections and keys match without regard to case, as in DRAMsim3.
class IniFile {
public:
    IniFile(const std::string& text, std::string path);
    const std::string& path() const { return path_; }
    std::vector<IniEntry>& entries() { return entries_; }
    IniEntry* find(const std::string& section, const std::string& key);
    [[noreturn]] void fail(int line, const std::string& what) const
    {
        throw InputError(path_ + ":" + std::to_string(line) + ": " + what);
    }

private:
    void add(const std::string& section, const std::string& body, int line);
    std::string path_;
    std::vector<IniEntry> entries_;
};

IniFile::IniFile(const std::string& text, std::string path) : path_(std::move(path))
{
    std::istringstream in(text);
    std::string raw, section;
    bool inSection = false;
    for (int line = 1; std::getline(in, raw); ++line) {
        const std::string s = trim(raw.substr(0, raw.find_first_of(";#")));
        if (s.empty()) continue;
        if (s.front() == '[') {
            section = s.back() == ']' ? trim(s.substr(1, s.size() - 2)) : "";
            if (section.empty()) fail(line, "expected '[section]' (got '" + s + "')");
            inSection = true;
        } else if (!inSection) {
            fail(line, "'" + s + "' comes before the first [section]");
        } else {
            add(section, s, line);
        }
    }
}

void IniFile::add(const std::string& section, const std::string& body, int line)
{
    const size_t eq = body.find('=');
    const std::string key = trim(body.substr(0, eq));
    if (eq == std::string::npos || key.empty())
        fail(line, "[" + section + "]: expected 'key = value' (got '" + body + "')");
    if (const IniEntry* first = find(section, key))
        fail(line,
             "[" + section + "] " + key + ": duplicate key (first set on line " + std::to_string(first->line) + ")");
    entries_.push_back({section, key, trim(body.substr(eq + 1)), line, false, ""});
}

IniEntry* IniFile::find(const std::string& section, const std::string& key)
{
    const std::string s = lower(section), k = lower(key);
    for (IniEntry& e : entries_)
        if (lower(e.section) == s && lower(e.key) == k) return &e;
    return nullptr;
}

// The device as DRAMsim3 reads it, columns already per device_width bits.
struct Device {
    std::string protocol;
    uint32_t bankgroups = 0, banksPerGroup = 0, rows = 0, deviceWidth = 0, bl = 0;
    uint64_t columns = 0;
    double tCkNs = 0;
    uint32_t cl = 0, tRcd = 0, tRp = 0, tRas = 0, tRfc = 0, tRefi = 0;
    std::vector<std::pair<std::string, uint32_t>> optionalTimings; // present ones, in key order
    uint32_t channels = 0, busWidth = 0, queueDepth = 32;
    std::string pagePolicy = "open", mapping = "chrobabgraco";
    uint64_t banks() const { return uint64_t(bankgroups) * banksPerGroup; }
};

class Translator {
public:
    explicit Translator(IniFile& ini) : ini_(ini) {}
    Dramsim3Import run();

private:
    IniEntry* get(const char* section, const char* key); // marks the entry used
    IniEntry& need(const char* section, const char* key);
    uint32_t count(const IniEntry& e) const;
    uint32_t powerOfTwo(const IniEntry& e) const;
    double real(const IniEntry& e) const;
    bool boolean(const IniEntry& e) const;
    void note(IniEntry& e, std::string why);
    [[noreturn]] void bad(const IniEntry& e, const std::string& why) const;

    void readStructure();
    void readTiming();
    uint32_t readRcd();
    void readSystem();
    std::string readMapping(const IniEntry& e) const;
    void readRefreshPolicy();
    void readRanks();
    void readPower();
    void emit();
    void listUnhonoured();

    IniFile& ini_;
    Device d_;
    Dramsim3Import out_;
    std::vector<std::string> extraNotes_;                          // settings without a line of their own
    std::vector<std::pair<std::string, std::string>> powerValues_; // dram.power.* from [power]
};

IniEntry* Translator::get(const char* section, const char* key)
{
    IniEntry* e = ini_.find(section, key);
    if (e) e->used = true;
    return e;
}

IniEntry& Translator::need(const char* section, const char* key)
{
    if (IniEntry* e = get(section, key)) return *e;
    throw InputError(ini_.path() + ": [" + section + "] " + key + ": required key missing");
}

void Translator::bad(const IniEntry& e, const std::string& why) const
{
    ini_.fail(e.line, "[" + e.section + "] " + e.key + ": " + why);
}

double Translator::real(const IniEntry& e) const
{
    const std::optional<double> v = parseReal(e.value);
    if (!v) bad(e, "not a number (got '" + e.value + "')");
    return *v;
}

uint32_t Translator::count(const IniEntry& e) const
{
    const double v = real(e);
    if (v < 0 || v != std::floor(v) || v > 4294967295.0)
        bad(e, "must be a whole number from 0 to 4294967295 (got '" + e.value + "')");
    return uint32_t(v);
}

uint32_t Translator::powerOfTwo(const IniEntry& e) const
{
    const uint32_t v = count(e);
    if (!isPowerOfTwo(v))
        bad(e, "must be a power of two, as DRAMsim3's address mapping takes its log2 (got '" + e.value + "')");
    return v;
}

// inih's words for a boolean.
bool Translator::boolean(const IniEntry& e) const
{
    const std::string v = lower(e.value);
    if (v == "true" || v == "yes" || v == "on" || v == "1") return true;
    if (v == "false" || v == "no" || v == "off" || v == "0") return false;
    bad(e, "must be true or false (got '" + e.value + "')");
}

void Translator::note(IniEntry& e, std::string why)
{
    e.used = true;
    e.reason = std::move(why);
}

void Translator::readStructure()
{
    IniEntry& p = need("dram_structure", "protocol");
    if (std::find(kProtocols.begin(), kProtocols.end(), p.value) == kProtocols.end())
        bad(p, "unknown protocol '" + p.value +
                   "' (expected DDR3, DDR4, GDDR5, GDDR5X, GDDR6, LPDDR, LPDDR3, LPDDR4, HBM or HBM2)");
    d_.protocol = p.value;
    d_.bankgroups = powerOfTwo(need("dram_structure", "bankgroups"));
    d_.banksPerGroup = powerOfTwo(need("dram_structure", "banks_per_group"));
    if (const IniEntry* e = get("dram_structure", "bankgroup_enable"); e && !boolean(*e)) {
        d_.banksPerGroup *= d_.bankgroups; // DRAMsim3 folds all banks into one group
        d_.bankgroups = 1;
    }
    d_.rows = powerOfTwo(need("dram_structure", "rows"));
    const IniEntry& columns = need("dram_structure", "columns");
    d_.columns = powerOfTwo(columns);
    d_.deviceWidth = powerOfTwo(need("dram_structure", "device_width"));
    const IniEntry& bl = need("dram_structure", "BL");
    d_.bl = powerOfTwo(bl);
    if (dramsim3BurstClocks(d_.protocol, d_.bl) == 0)
        bad(bl, "DRAMsim3 times a " + d_.protocol + " burst as BL/" + std::to_string(beatsPerClock(d_.protocol)) +
                    " clocks, which BL = " + bl.value + " does not fill");
    if (isGddr(d_.protocol))
        d_.columns *= d_.bl; // a GDDR file's column is one burst
    else if (isHbm(d_.protocol))
        d_.columns *= 2; // an HBM file's column is two beats
    if (d_.columns < d_.bl)
        bad(columns,
            "fewer device columns than BL = " + bl.value + " leave no column field (got '" + columns.value + "')");
}

void Translator::readTiming()
{
    const IniEntry& tck = need("timing", "tCK");
    d_.tCkNs = real(tck);
    if (!(d_.tCkNs > 0)) bad(tck, "must be a positive period in ns (got '" + tck.value + "')");
    if (IniEntry* al = get("timing", "AL"); al && count(*al) != 0)
        note(*al, "additive latency is not modelled; READ data follows after CL");
    d_.cl = count(need("timing", "CL"));
    d_.tRcd = readRcd();
    d_.tRp = count(need("timing", "tRP"));
    d_.tRas = count(need("timing", "tRAS"));
    d_.tRfc = count(need("timing", "tRFC"));
    d_.tRefi = count(need("timing", "tREFI"));
    static const std::pair<const char*, const char*> kOptional[] = {
        {"tRRD_S", "dram.t_rrd_s"}, {"tRRD_L", "dram.t_rrd_l"}, {"tCCD_S", "dram.t_ccd_s"},
        {"tCCD_L", "dram.t_ccd_l"}, {"tFAW", "dram.t_faw"},     {"tRTP", "dram.t_rtp"}};
    for (const auto& [name, key] : kOptional)
        if (const IniEntry* e = get("timing", name)) d_.optionalTimings.emplace_back(key, count(*e));
}

// ACT -> READ: tRCD, except on GDDR, where DRAMsim3 uses tRCDRD (timing.cc).
uint32_t Translator::readRcd()
{
    IniEntry* rcd = ini_.find("timing", "tRCD");
    IniEntry* rcdrd = ini_.find("timing", "tRCDRD");
    if (!isGddr(d_.protocol)) {
        if (rcdrd) note(*rcdrd, "DRAMsim3 reads it for GDDR5, GDDR5X and GDDR6 only; ACT -> READ is tRCD");
        return count(need("timing", "tRCD"));
    }
    if (!rcdrd && !rcd)
        throw InputError(ini_.path() + ": [timing] tRCDRD: required key missing (" + d_.protocol +
                         " times ACT -> READ with tRCDRD)");
    if (!rcdrd) return count(need("timing", "tRCD"));
    if (rcd) note(*rcd, "DRAMsim3 times a " + d_.protocol + " ACT -> READ with tRCDRD = " + rcdrd->value);
    return count(need("timing", "tRCDRD"));
}

void Translator::readSystem()
{
    d_.channels = powerOfTwo(need("system", "channels"));
    const IniEntry& bus = need("system", "bus_width");
    d_.busWidth = powerOfTwo(bus);
    if (d_.busWidth < 8 || d_.busWidth < d_.deviceWidth)
        bad(bus, "must be at least 8 and a multiple of device_width = " + std::to_string(d_.deviceWidth) + " (got '" +
                     bus.value + "')");
    if (const IniEntry* e = get("system", "address_mapping")) d_.mapping = readMapping(*e);
    if (const IniEntry* e = get("system", "row_buf_policy")) {
        if (e->value == "OPEN_PAGE")
            d_.pagePolicy = "open";
        else if (e->value == "CLOSE_PAGE")
            d_.pagePolicy = "closed";
        else
            bad(*e, "must be OPEN_PAGE or CLOSE_PAGE (got '" + e->value + "')");
    }
    if (const IniEntry* e = get("system", "trans_queue_size")) d_.queueDepth = count(*e);
    readRefreshPolicy();
    readRanks();
}

// Six distinct fields, most significant first; lower-cased.
std::string Translator::readMapping(const IniEntry& e) const
{
    static const std::set<std::string> kFields = {"ch", "ra", "bg", "ba", "ro", "co"};
    const std::string m = lower(e.value);
    std::set<std::string> seen;
    bool ok = m.size() == 12;
    for (size_t i = 0; ok && i < m.size(); i += 2)
        ok = kFields.count(m.substr(i, 2)) && seen.insert(m.substr(i, 2)).second;
    if (!ok)
        bad(e, "must be six distinct two-letter fields from ch, ra, bg, ba, ro, co, most significant first (got '" +
                   e.value + "')");
    return m;
}

void Translator::readRefreshPolicy()
{
    IniEntry* e = get("system", "refresh_policy");
    if (!e || e->value == "RANK_LEVEL_SIMULTANEOUS") return;
    if (e->value == "RANK_LEVEL_STAGGERED")
        note(*e, "DRAMsim3 staggers all-bank REFs across ranks, tREFI / ranks apart; the model refreshes its one rank "
                 "every tREFI");
    else if (e->value == "BANK_LEVEL_STAGGERED")
        note(*e, "per-bank refresh is not modelled; the model refreshes all banks at once every tREFI");
    else
        bad(*e,
            "must be RANK_LEVEL_SIMULTANEOUS, RANK_LEVEL_STAGGERED or BANK_LEVEL_STAGGERED (got '" + e->value + "')");
}

std::string megabytes(uint64_t bytes)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.10g MB", double(bytes) / double(1 << 20));
    return buf;
}

// DRAMsim3: ranks = channel_size / rank capacity, at least one, 1024 MB when absent.
void Translator::readRanks()
{
    const uint64_t rankBytes = d_.rows * d_.columns * d_.banks() * (d_.busWidth / 8);
    IniEntry* size = get("system", "channel_size");
    const uint64_t channelBytes = uint64_t(size ? count(*size) : 1024) << 20;
    const uint64_t ranks = channelBytes / rankBytes;
    std::string why;
    if (ranks == 0 && size)
        why = "less than one rank of " + megabytes(rankBytes) + "; DRAMsim3 uses one rank, as the model does";
    if (ranks > 1)
        why = std::to_string(ranks) + " ranks of " + megabytes(rankBytes) + "; the model has one rank per channel";
    if (ranks > 0 && channelBytes % rankBytes != 0 && size)
        why += std::string(why.empty() ? "" : "; ") + "DRAMsim3 rounds it down to " + megabytes(ranks * rankBytes);
    if (why.empty()) return;
    if (size)
        note(*size, why);
    else
        extraNotes_.push_back("[system] channel_size absent = DRAMsim3's default 1024 (" + why + ")");
}

// [power]: VDD and the IDD currents the energy model uses become dram.power.* (the
// rest stays listed); the devices of a rank, bus_width / device_width.
void Translator::readPower()
{
    static const char* const kUsed[] = {"vdd", "idd0", "idd2n", "idd3n", "idd4r", "idd4w", "idd5ab"};
    for (IniEntry& e : ini_.entries()) {
        if (lower(e.section) != "power") continue;
        out_.power[e.key] = real(e);
        for (const char* k : kUsed)
            if (lower(e.key) == k) {
                e.used = true;
                powerValues_.emplace_back("dram.power." + std::string(k), e.value);
            }
    }
    powerValues_.emplace_back("dram.power.devices", std::to_string(d_.busWidth / d_.deviceWidth));
}

std::string mhzText(double tCkNs)
{
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", 1000.0 / tCkNs);
    return buf;
}

void Translator::emit()
{
    const auto put = [this](const std::string& key, const std::string& value) { out_.values.emplace_back(key, value); };
    const auto num = [](uint64_t v) { return std::to_string(v); };
    const auto str = [](const std::string& s) { return "\"" + s + "\""; };
    put("dram.model", str("banked"));
    put("dram.refresh", "true");
    put("dram.clock_mhz", mhzText(d_.tCkNs));
    put("dram.channels", num(d_.channels));
    put("dram.banks", num(d_.banks()));
    put("dram.bank_groups", num(d_.bankgroups));
    put("dram.rows", num(d_.rows));
    put("dram.burst_bytes", num(uint64_t(d_.busWidth / 8) * d_.bl));
    put("dram.row_bytes", num(d_.columns * (d_.busWidth / 8)));
    put("dram.t_burst", num(dramsim3BurstClocks(d_.protocol, d_.bl)));
    put("dram.t_cl", num(d_.cl));
    put("dram.t_rcd", num(d_.tRcd));
    put("dram.t_rp", num(d_.tRp));
    put("dram.t_ras", num(d_.tRas));
    put("dram.t_rfc", num(d_.tRfc));
    put("dram.t_refi", num(d_.tRefi));
    for (const auto& [key, v] : d_.optionalTimings) put(key, num(v));
    put("dram.page_policy", str(d_.pagePolicy));
    put("dram.queue_depth", num(d_.queueDepth));
    put("dram.address_mapping", str(d_.mapping));
    for (const auto& [key, v] : powerValues_) put(key, v);
}

// Every entry not translated, in file order, then the settings without a line.
void Translator::listUnhonoured()
{
    for (IniEntry& e : ini_.entries()) {
        if (!e.used) note(e, reasonFor(e.section, e.key));
        if (!e.reason.empty())
            out_.unhonoured.push_back("[" + e.section + "] " + e.key + " = " + e.value + " (" + e.reason + ")");
    }
    out_.unhonoured.insert(out_.unhonoured.end(), extraNotes_.begin(), extraNotes_.end());
}

Dramsim3Import Translator::run()
{
    readStructure();
    readTiming();
    readSystem();
    readPower();
    out_.protocol = d_.protocol;
    emit();
    listUnhonoured();
    return out_;
}

} // namespace

uint32_t dramsim3BurstClocks(const std::string& protocol, uint32_t bl)
{
    const uint32_t k = beatsPerClock(protocol);
    return bl % k == 0 ? bl / k : 0;
}

Dramsim3Import importDramsim3IniText(const std::string& text, const std::string& path)
{
    IniFile ini(text, path);
    return Translator(ini).run();
}

Dramsim3Import importDramsim3Ini(const std::string& path)
{
    // A device file is a regular file: /dev/zero or a FIFO would be read for ever.
    std::error_code ec;
    if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
        throw InputError(path + ": not a regular file (a DRAMsim3 device file is expected)");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path + ": cannot open the DRAMsim3 device file");
    std::ostringstream text;
    text << in.rdbuf();
    return importDramsim3IniText(text.str(), path);
}

} // namespace grug
