#include "LadderCommand.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include <sys/wait.h>

#include <nlohmann/json.hpp>

#include "AtomicFile.h"
#include "Params.h"
#include "SchemeReport.h"
#include "geometry/Error.h"

namespace fs = std::filesystem;

namespace grug {

namespace {

std::string quote(const std::string& s)
{
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

struct Rung {
    std::string name;
    std::vector<std::string> args; // extra run arguments
};

nlohmann::json readJson(const fs::path& p)
{
    std::ifstream f(p);
    if (!f) throw InputError(p.string() + ": missing (the rung did not finish)");
    return nlohmann::json::parse(f);
}

// The timed figures compared against the reference, per scheme.
struct Figures {
    double cycles = 0, raysPerSecond = 0, tableWait = 0, nocWait = 0, dramLatency = 0, overlap = 0;
    double dramPj = 0, onChipPj = 0, totalPj = 0; // energy per ray (schemes.*.energy.per_ray_pj)
    std::vector<double> channelGbps;
};

// t: the scheme's timed report; energy: its energy block.
Figures figures(const TimedReport& t, const EnergyReport& energy)
{
    Figures f;
    f.dramPj = energy.perRayPj.dram;
    f.onChipPj = energy.perRayPj.onChip;
    f.totalPj = energy.perRayPj.total;
    f.cycles = double(t.totalCycles);
    f.raysPerSecond = t.raysPerSecondModelled;
    f.nocWait = t.interconnect.requestWait.meanNs;
    f.dramLatency = t.dram.latency.meanNs;
    if (t.tableMemory) f.tableWait = t.tableMemory->wait.meanNs;
    if (t.overlap) f.overlap = t.overlap->hiddenFraction;
    for (const DramChannelReport& c : t.dram.channels) f.channelGbps.push_back(c.bandwidthGbps);
    return f;
}

// A rung's schemes, typed (a figure missing from its stats.json is an error naming both).
using RungSchemes = std::map<std::string, SchemeReport>;
RungSchemes rungSchemes(const nlohmann::json& stats, const fs::path& file)
{
    try {
        return schemeReports(stats);
    } catch (const stats::StatsError& e) {
        throw InputError(file.string() + ": " + e.what());
    }
}

// The timed report of a rung's scheme (the rung ran timed).
const TimedReport& timedOf(const RungSchemes& r, const std::string& scheme)
{
    const SchemeReport& s = r.at(scheme);
    if (!s.timed) throw InputError("ladder: scheme " + scheme + " of the reference rung has no timed report");
    return *s.timed;
}

// The last `n` non-empty lines of a file, each indented, for a failure message.
std::string lastLines(const fs::path& p, size_t n)
{
    std::ifstream f(p);
    std::vector<std::string> lines;
    for (std::string l; std::getline(f, l);)
        if (!l.empty()) lines.push_back(l);
    std::string out;
    for (size_t i = lines.size() > n ? lines.size() - n : 0; i < lines.size(); ++i) out += "\n    " + lines[i];
    return out;
}

// Runs one rung's `grugsim run` (stderr kept in its folder as stderr.txt; with
// `relay`, its warnings are shown too: every rung runs the same workload, so the
// first rung's say it once). Returns the ladder's exit code: 0, or the rung's own
// code with a message naming it, the rung's exit code (not a wait status) and the
// end of its error text.
int runRung(const std::string& cmd, const fs::path& dir, const std::string& name, bool relay)
{
    fs::create_directories(dir);
    const fs::path err = dir / "stderr.txt";
    const int status = std::system((cmd + " 2> " + quote(err.string())).c_str());
    if (status == 0) {
        std::ifstream f(err);
        for (std::string l; relay && std::getline(f, l);)
            if (l.rfind("grugsim: warning:", 0) == 0) std::cerr << l << "\n";
        return 0;
    }
    std::string how;
    int code = 2;
    if (status == -1) {
        how = "could not be started";
    } else if (WIFEXITED(status)) {
        code = WEXITSTATUS(status);
        how = "failed with exit code " + std::to_string(code);
    } else if (WIFSIGNALED(status)) {
        code = 128 + WTERMSIG(status);
        how = std::string("was killed by signal ") + std::to_string(WTERMSIG(status)) + " (" +
              strsignal(WTERMSIG(status)) + ")";
    }
    std::cerr << "ladder: rung '" << name << "' " << how << "; its error:" << lastLines(err, 10)
              << "\n  command: " << cmd << "\n";
    return code == 0 ? 2 : code;
}

// Every rung's configuration, validated as its `run` will (--config, flags, --set;
// the rung's --mode is a flag, its --set come last) before the first rung runs, so
// a value a later rung refuses (fixed_priority arbitration in LT) fails up front.
void validateRungs(const LadderOptions& opt, const std::vector<Rung>& rungs)
{
    for (const Rung& r : rungs) {
        Config c;
        if (!opt.configFile.empty()) c.load(opt.configFile);
        for (const FlagOverride& f : opt.flagOverrides) c.set(f.key, f.value, f.flag);
        for (size_t i = 0; i + 1 < r.args.size(); i += 2)
            if (r.args[i] == "--mode") c.set("run.mode", r.args[i + 1], "--mode");
        for (const auto& s : opt.sets) c.setAssignment(s);
        for (size_t i = 0; i + 1 < r.args.size(); i += 2)
            if (r.args[i] == "--set") c.setAssignment(r.args[i + 1]);
        try {
            (void)Params::fromConfig(c);
            c.checkAllRead();
        } catch (const InputError& e) {
            throw InputError("ladder: rung '" + r.name + "' (nothing run): " + e.what());
        }
    }
}

double relErr(double x, double ref)
{
    if (ref == 0.0) return x == 0.0 ? 0.0 : 1.0;
    return std::abs(x - ref) / std::abs(ref);
}

// The rungs: functional, LT at each quantum with and without contention, AT with a
// fixed-latency DRAM, the AT reference, then the fixed DRAM calibrated from it.
std::vector<Rung> ladderRungs(const LadderOptions& opt)
{
    std::vector<Rung> rungs;
    rungs.push_back({"functional", {"--mode", "functional"}});
    for (double q : opt.quantaNs) {
        char name[64];
        std::snprintf(name, sizeof name, "lt q=%gns", q);
        rungs.push_back(
            {name, {"--mode", "lt", "--set", "lt.quantum_ns=" + std::to_string(q), "--set", "lt.contention=true"}});
        std::snprintf(name, sizeof name, "lt q=%gns nocont", q);
        rungs.push_back(
            {name, {"--mode", "lt", "--set", "lt.quantum_ns=" + std::to_string(q), "--set", "lt.contention=false"}});
    }
    rungs.push_back({"at fixed-dram", {"--mode", "at", "--set", "dram.model=fixed"}});
    rungs.push_back({"at (reference)", {"--mode", "at"}});
    // The fixed-latency DRAM set from the reference run: its mean DRAM latency and the
    // banked model's peak bandwidth (what banks, rows and scheduling add beyond a mean).
    // It runs after the reference, whose figures it needs: its values come from them
    // (calibratedArgs); checked up front with the rest.
    rungs.push_back({"at fixed-dram (cal.)", {"--mode", "at", "--set", "dram.model=fixed"}});
    return rungs;
}

// The calibrated rung's arguments, from the reference rung's stats.
std::vector<std::string> calibratedArgs(const RungSchemes& ref)
{
    double totalNs = 0, count = 0, peak = 0;
    for (const auto& [name, _] : ref) {
        const DramReport& d = timedOf(ref, name).dram;
        totalNs += d.latency.totalNs;
        count += double(d.latency.count);
        peak = std::max(peak, d.peakGbps);
    }
    char lat[32], bw[32];
    std::snprintf(lat, sizeof lat, "%.3f", count > 0 ? totalNs / count : 0.0);
    std::snprintf(bw, sizeof bw, "%.3f", peak);
    return {"--mode", "at",
            "--set",  "dram.model=fixed",
            "--set",  std::string("dram.fixed_latency_ns=") + lat,
            "--set",  std::string("dram.fixed_gbps=") + bw};
}

// `grugsim run` with the options every rung shares.
std::string commonCommand(const LadderOptions& opt)
{
    // -j 1: a rung's schemes one after the other, so that each wall time is its own
    // alone on the machine (the rungs' times are compared).
    std::string common = quote(opt.self) + " run -q -j 1";
    if (!opt.configFile.empty()) common += " --config " + quote(opt.configFile);
    for (const FlagOverride& f : opt.flagOverrides) common += " " + f.flag + " " + quote(f.value);
    for (const auto& s : opt.sets) common += " --set " + quote(s);
    if (!opt.cacheDir.empty()) common += " --cache-dir " + quote(opt.cacheDir);
    return common;
}

// Whether every rung's functional figures equal the first rung's (each difference named).
bool functionalIdentical(const std::vector<Rung>& rungs, const std::vector<RungSchemes>& reports,
                         const std::vector<std::string>& schemes)
{
    using stats::toJson;
    bool identical = true;
    for (size_t i = 1; i < rungs.size(); ++i)
        for (const auto& s : schemes) {
            const auto found = reports[i].find(s);
            const SchemeReport& a = reports[0].at(s);
            static const SchemeReport kNone;
            const SchemeReport& b = found != reports[i].end() ? found->second : kNone;
            bool same = found != reports[i].end() && toJson(a.reads) == toJson(b.reads) && a.hits == b.hits &&
                        toJson(a.perRay.traversalReads) == toJson(b.perRay.traversalReads) &&
                        a.byRayType.size() == b.byRayType.size();
            for (const auto& [type, ta] : a.byRayType) {
                const auto tb = b.byRayType.find(type);
                same = same && tb != b.byRayType.end() && ta.rays == tb->second.rays && ta.hits == tb->second.hits &&
                       ta.reads == tb->second.reads && ta.traversalReads == tb->second.traversalReads &&
                       ta.bytes == tb->second.bytes;
            }
            if (!same) {
                identical = false;
                std::cerr << "ladder: rung '" << rungs[i].name << "' changed the functional figures of " << s << "\n";
            }
        }
    return identical;
}

// A rung's simulation seconds: the timed kernel's, or the schemes' functional walls.
double wallSeconds(const nlohmann::json& t)
{
    if (t.contains("simulation_wall_seconds")) return t["simulation_wall_seconds"].get<double>();
    double w = 0;
    for (const auto& [_, s] : t["schemes"].items()) w += s["wall_seconds"].get<double>();
    return w;
}

const char* const kErrorKeys[] = {
    "total_cycles", "rays_per_second",     "bandwidth_per_channel_max", "table_wait",    "noc_wait", "dram_latency",
    "overlap",      "dram_energy_per_ray", "on_chip_energy_per_ray",    "energy_per_ray"};

// The errors of a timed rung's figures against the reference's, for one scheme.
nlohmann::json figureErrors(const Figures& f, const Figures& r)
{
    double bw = 0;
    for (size_t c = 0; c < f.channelGbps.size() && c < r.channelGbps.size(); ++c)
        bw = std::max(bw, relErr(f.channelGbps[c], r.channelGbps[c]));
    return {{"total_cycles", relErr(f.cycles, r.cycles)},
            {"rays_per_second", relErr(f.raysPerSecond, r.raysPerSecond)},
            {"bandwidth_per_channel_max", bw},
            {"table_wait", relErr(f.tableWait, r.tableWait)},
            {"noc_wait", relErr(f.nocWait, r.nocWait)},
            {"dram_latency", relErr(f.dramLatency, r.dramLatency)},
            {"overlap", relErr(f.overlap, r.overlap)},
            {"dram_energy_per_ray", relErr(f.dramPj, r.dramPj)},
            {"on_chip_energy_per_ray", relErr(f.onChipPj, r.onChipPj)},
            {"energy_per_ray", relErr(f.totalPj, r.totalPj)}};
}

// The ladder's table, ladder.csv and ladder.json rows: one per rung and scheme.
struct LadderTable {
    nlohmann::json out;
    std::ostringstream csv;
};

void addRow(LadderTable& tab, const std::string& rung, const std::string& s, double w, double refWall, double rays,
            const RungSchemes& stats, const RungSchemes& refStats)
{
    nlohmann::json row = {{"rung", rung},
                          {"scheme", s},
                          {"wall_seconds", w},
                          {"rays_per_wall_second", w > 0 ? rays / w : 0.0},
                          {"speedup_vs_reference", w > 0 ? refWall / w : 0.0}};
    std::string errs =
        "       -         -         -         -         -         -         -         -         -         -";
    const auto it = stats.find(s);
    if (it != stats.end() && it->second.timed) {
        const Figures f = figures(*it->second.timed, it->second.energy);
        const Figures r = figures(timedOf(refStats, s), refStats.at(s).energy);
        row["error"] = figureErrors(f, r);
        row["energy_per_ray_pj"] = {{"dram", f.dramPj}, {"on_chip", f.onChipPj}, {"total", f.totalPj}};
        errs.clear();
        for (const char* k : kErrorKeys) {
            char buf[32];
            std::snprintf(buf, sizeof buf, "%s%8.1f%%", errs.empty() ? "" : " ", 100 * row["error"][k].get<double>());
            errs += buf;
        }
    }
    std::printf("%-22s %-5s %9.3f %11.0f %7.1fx %s\n", rung.c_str(), s.c_str(), w, w > 0 ? rays / w : 0.0,
                w > 0 ? refWall / w : 0.0, errs.c_str());
    tab.csv << '"' << rung << "\"," << s << "," << w << "," << (w > 0 ? rays / w : 0.0) << ","
            << (w > 0 ? refWall / w : 0.0);
    if (row.contains("error")) {
        for (const char* k : kErrorKeys) tab.csv << "," << row["error"][k].get<double>();
    } else {
        tab.csv << ",,,,,,,,,,";
    }
    tab.csv << "\n";
    tab.out["rungs"].push_back(row);
}

void plotLadder(const LadderOptions& opt)
{
#ifdef GRUG_SOURCE_DIR
    // The plot needs matplotlib; without it the CSV and JSON are the result.
    const std::string plot = std::string(GRUG_SOURCE_DIR) + "/scripts/plot_ladder.py";
    if (fs::exists(plot) && fs::exists("/usr/bin/python3")) {
        const std::string cmd = "/usr/bin/python3 " + quote(plot) + " " + quote(opt.outDir) + " 2>/dev/null";
        if (std::system(cmd.c_str()) == 0) std::printf("plot: %s\n", (fs::path(opt.outDir) / "ladder.png").c_str());
    }
#else
    (void)opt;
#endif
}

} // namespace

int ladderCommand(const LadderOptions& opt)
{
    std::vector<Rung> rungs = ladderRungs(opt);
    validateRungs(opt, rungs);
    const size_t calibrated = rungs.size() - 1, ref = calibrated - 1;
    fs::create_directories(opt.outDir);
    const std::string common = commonCommand(opt);
    std::vector<nlohmann::json> stats, timing;
    std::vector<RungSchemes> reports;
    for (size_t i = 0; i < rungs.size(); ++i) {
        const fs::path dir = fs::path(opt.outDir) / ("rung" + std::to_string(i));
        if (i == calibrated) rungs[i].args = calibratedArgs(reports[ref]);
        std::string cmd = common + " --out " + quote(dir.string());
        for (const auto& a : rungs[i].args) cmd += " " + quote(a);
        if (!opt.quiet) std::cerr << "ladder: " << rungs[i].name << " ...\n";
        if (const int rc = runRung(cmd, dir, rungs[i].name, i == 0); rc != 0) return rc;
        stats.push_back(readJson(dir / "stats.json"));
        reports.push_back(rungSchemes(stats.back(), dir / "stats.json"));
        timing.push_back(readJson(dir / "timing.json"));
    }
    std::vector<std::string> schemes;
    for (const auto& [name, _] : reports[0]) schemes.push_back(name);
    const bool identical = functionalIdentical(rungs, reports, schemes);

    const double rays = double(stats[0]["workload"]["rays"].get<uint64_t>());
    LadderTable tab;
    tab.out = {{"scene", stats[0]["scene"]["source"]}, {"rays", rays}, {"identical_functional_figures", identical}};
    tab.csv << "rung,scheme,wall_s,rays_per_wall_s,speedup_vs_ref,err_cycles,err_rays_per_s,err_bandwidth_max_channel,"
               "err_table_wait,err_noc_wait,err_dram_latency,err_overlap,err_dram_energy_per_ray,err_on_chip_energy_"
               "per_ray,"
               "err_energy_per_ray\n";
    std::printf("%-22s %-5s %9s %11s %8s %9s %9s %9s %9s %9s %9s %9s %9s %9s %9s\n", "rung", "schem", "wall s",
                "rays/wall-s", "speedup", "cycles", "rays/s", "bw/chan", "table", "noc", "dram lat", "overlap",
                "E dram", "E chip", "E ray");
    for (size_t i = 0; i < rungs.size(); ++i)
        for (const auto& s : schemes)
            addRow(tab, rungs[i].name, s, wallSeconds(timing[i]), wallSeconds(timing[ref]), rays, reports[i],
                   reports[ref]);
    std::printf("functional figures identical on every rung: %s\n", identical ? "yes" : "NO");
    writeFileAtomic((fs::path(opt.outDir) / "ladder.csv").string(), tab.csv.str());
    writeFileAtomic((fs::path(opt.outDir) / "ladder.json").string(), tab.out.dump(2) + "\n");
    plotLadder(opt);
    return identical ? 0 : 3;
}

} // namespace grug
