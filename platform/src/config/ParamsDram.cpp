// The [dram] table and its device presets. A preset fills the organisation and
// timing keys as if they were written where `dram.preset` is (see Config.h for
// the layering); configs/README.md says where each number comes from.
#include "Params.h"

#include <charconv>
#include <filesystem>

#include "DramConfig.h"
#include "Dramsim3Ini.h"
#include "Config.h"
#include "SchemaReader.h"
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

// dram.import: a DRAMsim3 device file read as a preset written where the key is. A
// relative path resolves against the config file that names it (the working folder
// for --set).
void applyImport(Config& c, DramParams& p)
{
    p.importPath = c.getString("dram.import", p.importPath,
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

// The rules between DRAM keys (DramConfig::conflict, the model's own): each names
// the key written last (Config::later), with the other's value.
void checkDram(Config& c, const DramParams& p)
{
    const auto k = p.conflict();
    if (!k) return;
    const std::string key = "dram." + k->key, other = "dram." + k->other;
    if (!k->other.empty() && c.later(key, other) == other) c.fail(other, k->otherMessage);
    c.fail(key, k->message);
}

} // namespace

DramParams DramParams::fromConfig(Config& c)
{
    DramParams p;
    applyImport(c, p);
    p.preset = c.getEnum("dram.preset", p.preset, {"", "gddr3", "gddr6", "ddr4"},
                         "Device preset: sets the defaults of clock_mhz, channels, banks, row_bytes, burst_bytes and "
                         "the t_* keys; keys written beside it or later override it.");
    c.applyPreset("dram.preset", presetValues(p.preset));
    readTable(c, "dram", static_cast<DramConfig&>(p)); // the model's own keys (DramConfig.h)
    checkDram(c, p);
    return p;
}

DramConfig DramParams::toConfig() const
{
    return static_cast<const DramConfig&>(*this).validated();
}

} // namespace grug
