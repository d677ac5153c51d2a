// The DRAM trace replay command; see DramReplayCommand.h.
#include "DramReplayCommand.h"

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "AtomicFile.h"
#include "Config.h"
#include "DramReplay.h"
#include "DramTrace.h"
#include "Params.h"
#include "geometry/Error.h"

namespace grug {

namespace fs = std::filesystem;

namespace {

nlohmann::json latencyJson(const std::vector<uint64_t>& ps, uint64_t tck)
{
    const LatencySummary s = summariseLatency(ps);
    const auto ns = [](double v) { return v * 1e-3; };
    return {{"count", s.count},
            {"mean_ns", ns(s.meanPs)},
            {"p50_ns", ns(double(s.p50Ps))},
            {"p99_ns", ns(double(s.p99Ps))},
            {"max_ns", ns(double(s.maxPs))},
            {"mean_cycles", s.meanPs / double(tck)},
            {"p50_cycles", double(s.p50Ps) / double(tck)},
            {"p99_cycles", double(s.p99Ps) / double(tck)},
            {"max_cycles", double(s.maxPs) / double(tck)}};
}

double hitRate(uint64_t hits, uint64_t misses, uint64_t empties)
{
    const uint64_t n = hits + misses + empties;
    return n ? double(hits) / double(n) : 0.0;
}

// offsetPs: the sidecar's arrival_offset_mean_ps (0 without one). A trace names the
// clock edge at or after each arrival; the recorded run measured from the arrival
// itself, so means "from arrival" add the offset back: to every request for the
// latency with backlog, to those that entered at once for the controller's.
nlohmann::json figures(const DramReplayResult& r, const DramConfig& cfg, double offsetPs)
{
    const uint64_t tck = cfg.clockPs();
    const uint64_t busyPs = r.lastFinishPs > r.firstArrivalPs ? r.lastFinishPs - r.firstArrivalPs : 0;
    const auto gbps = [&](uint64_t bytes) { return busyPs ? double(bytes) / (double(busyPs) * 1e-12) * 1e-9 : 0.0; };
    const DramStats& st = r.stats;
    nlohmann::json channels = nlohmann::json::array();
    for (size_t c = 0; c < r.channels.size(); ++c) {
        const DramStats& s = r.channels[c];
        nlohmann::json banks = nlohmann::json::array();
        for (const DramBankCounts& b : r.banks[c])
            banks.push_back({{"bursts", b.bursts},
                             {"row_hits", b.rowHits},
                             {"row_misses", b.rowMisses},
                             {"row_empties", b.rowEmpties},
                             {"row_hit_rate", hitRate(b.rowHits, b.rowMisses, b.rowEmpties)}});
        channels.push_back({{"bursts", s.bursts},
                            {"bytes", s.bytes},
                            {"bandwidth_gbps", gbps(s.bytes)},
                            {"percent_of_peak", 100.0 * gbps(s.bytes) * 1e9 / cfg.channelPeakBytesPerSecond()},
                            {"row_hit_rate", hitRate(s.rowHits, s.rowMisses, s.rowEmpties)},
                            {"bank_conflicts", s.bankConflicts},
                            {"banks", banks}});
    }
    nlohmann::json j = {{"requests", r.latencyPs.size()},
                        {"bursts", st.bursts},
                        {"bytes", r.bytes},
                        {"latency", latencyJson(r.latencyPs, tck)},
                        {"busy_ns", double(busyPs) * 1e-3},
                        {"bandwidth_gbps", gbps(r.bytes)},
                        {"peak_gbps", cfg.peakBytesPerSecond() * 1e-9},
                        {"percent_of_peak", 100.0 * gbps(r.bytes) * 1e9 / cfg.peakBytesPerSecond()},
                        {"row_hits", st.rowHits},
                        {"row_misses", st.rowMisses},
                        {"row_empties", st.rowEmpties},
                        {"row_hit_rate", hitRate(st.rowHits, st.rowMisses, st.rowEmpties)},
                        {"bank_conflicts", st.bankConflicts},
                        {"refreshes", st.refreshes},
                        {"channels", channels}};
    j["latency"]["mean_from_arrival_ns"] = j["latency"]["mean_ns"].get<double>() + offsetPs * 1e-3;
    DramEnergyPj total;
    nlohmann::json perChannel = nlohmann::json::array();
    for (const DramEnergyPj& e : replayEnergy(cfg, r)) {
        total += e;
        perChannel.push_back(e.total());
    }
    const double seconds = double(r.lastFinishPs) * 1e-12;
    j["energy"] = {{"activate_pj", total.activate},
                   {"read_pj", total.read},
                   {"refresh_pj", total.refresh},
                   {"active_standby_pj", total.activeStandby},
                   {"precharged_standby_pj", total.prechargedStandby},
                   {"total_pj", total.total()},
                   {"average_power_mw", seconds > 0 ? total.total() * 1e-12 / seconds * 1e3 : 0.0},
                   {"channels_total_pj", perChannel},
                   {"interval", "0 to the last data beat (standby over the whole interval)"}};
    if (!r.controllerPs.empty()) {
        j["controller_latency"] = latencyJson(r.controllerPs, tck);
        const double n = double(r.controllerPs.size());
        j["controller_latency"]["mean_from_arrival_ns"] =
            j["controller_latency"]["mean_ns"].get<double>() + offsetPs * 1e-3 * double(r.enteredAtArrival) / n;
    }
    return j;
}

// The sidecar of a grugsim trace, when there is one: how its requests split into
// bursts, and the device it was recorded on (a replay on another device is allowed,
// and said).
nlohmann::json readSidecar(const std::string& trace)
{
    const std::string path = trace + ".json";
    std::ifstream in(path);
    if (!in) return nullptr;
    try {
        return nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& e) {
        throw InputError(path + ": not a trace sidecar: " + e.what());
    }
}

std::vector<std::string> deviceDifferences(const nlohmann::json& side, const DramConfig& d)
{
    std::vector<std::string> out;
    const auto check = [&](const char* key, const nlohmann::json& mine) {
        if (side.contains(key) && side[key] != mine)
            out.push_back(std::string(key) + " " + side[key].dump() + " in the trace's run, " + mine.dump() + " here");
    };
    check("clock_ps", d.clockPs());
    check("channels", d.channels);
    check("banks", d.banks);
    check("bank_groups", d.bankGroups);
    check("row_bytes", d.rowBytes);
    check("burst_bytes", d.burstBytes);
    check("address_mapping", d.addressMapping);
    return out;
}

double relError(double x, double ref)
{
    return ref != 0 ? (x - ref) / ref : 0.0;
}

nlohmann::json ltVsAt(const nlohmann::json& lt, const nlohmann::json& at)
{
    nlohmann::json j;
    for (const char* k : {"mean_ns", "mean_from_arrival_ns", "p50_ns", "p99_ns", "max_ns"})
        j["latency_" + std::string(k)] = relError(lt["latency"][k].get<double>(), at["latency"][k].get<double>());
    for (const char* k : {"bandwidth_gbps", "row_hit_rate"}) j[k] = relError(lt[k].get<double>(), at[k].get<double>());
    return j;
}

void printSummary(const nlohmann::json& j, const char* mode)
{
    const nlohmann::json& f = j[mode];
    std::printf("%-4s requests %llu  latency mean %.2f ns (p50 %.2f, p99 %.2f, max %.2f)  %.2f GB/s (%.1f %% of "
                "peak)  row hits %.1f %%\n",
                mode, (unsigned long long)f["requests"].get<uint64_t>(), f["latency"]["mean_ns"].get<double>(),
                f["latency"]["p50_ns"].get<double>(), f["latency"]["p99_ns"].get<double>(),
                f["latency"]["max_ns"].get<double>(), f["bandwidth_gbps"].get<double>(),
                f["percent_of_peak"].get<double>(), 100.0 * f["row_hit_rate"].get<double>());
}

} // namespace

int dramReplayCommand(const DramReplayOptions& opt)
{
    if (opt.mode != "at" && opt.mode != "lt") throw InputError("--mode: expected at or lt (got '" + opt.mode + "')");
    Config cfg;
    if (!opt.configFile.empty()) cfg.load(opt.configFile);
    for (const auto& s : opt.sets) cfg.setAssignment(s);
    const Params p = Params::fromConfig(cfg);
    cfg.checkAllRead();
    std::vector<std::string> warnings = p.dram.warnings;
    if (p.dram.model != DramModelKind::Banked)
        cfg.fail("dram.model", "a replay needs the banked model (a fixed-latency DRAM has no bursts)");
    const DramConfig d = p.dram.toConfig();
    checkFolderWritable(opt.outDir, "--out");
    const std::string statsPath = (fs::path(opt.outDir) / "stats.json").string();

    const std::vector<DramTraceLine> lines = readDramTrace(opt.trace);
    const nlohmann::json side = readSidecar(opt.trace);
    uint32_t maxRequestBytes = 0;
    double offsetPs = 0;
    std::vector<uint64_t> splitLines;
    if (!side.is_null()) {
        offsetPs = side.value("arrival_offset_mean_ps", 0.0);
        if (!opt.perLine) maxRequestBytes = side.value("max_request_bytes", 0u);
        if (!opt.perLine) splitLines = side.value("split_lines", std::vector<uint64_t>{});
        for (const std::string& w : deviceDifferences(side, d))
            warnings.push_back("the trace was recorded on another device: " + w);
    }
    for (const std::string& w : warnings) std::fprintf(stderr, "grugsim: warning: %s\n", w.c_str());
    const std::vector<ReplayRequest> reqs = requestsFromTrace(lines, d, maxRequestBytes, opt.trace, splitLines);

    nlohmann::json j;
    j["trace"] = {{"file", fs::path(opt.trace).filename().string()},
                  {"lines", lines.size()},
                  {"requests", reqs.size()},
                  {"grouping", maxRequestBytes > d.burstBytes
                                   ? "consecutive bursts at one cycle joined, up to the sidecar's max_request_bytes, "
                                     "except at its split_lines"
                                   : "one request per line"},
                  {"sidecar", !side.is_null()}};
    j["mode"] = opt.mode;
    j["config"] = cfg.resolvedJson()["dram"];
    j["warnings"] = warnings;
    j["at"] = figures(replayAt(d, reqs), d, offsetPs); // the reference, always
    if (opt.mode == "lt") {
        j["lt"] = figures(replayLt(d, reqs), d, offsetPs);
        j["lt_vs_at"] = ltVsAt(j["lt"], j["at"]);
    }
    std::error_code ec;
    fs::create_directories(opt.outDir, ec);
    if (ec) throw InputError("--out " + opt.outDir + ": cannot create the folder: " + ec.message());
    writeFileAtomic(statsPath, j.dump(2) + "\n");
    if (!opt.quiet) {
        printSummary(j, "at");
        if (opt.mode == "lt") printSummary(j, "lt");
        std::printf("stats: %s\n", statsPath.c_str());
    }
    return 0;
}

} // namespace grug
