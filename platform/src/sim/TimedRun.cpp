#include "TimedRun.h"

#include <chrono>
#include <filesystem>
#include <cstdio>
#include <sstream>

#include <unistd.h>

#include "AtomicFile.h"
#include "MemoryBudget.h"
#include "Progress.h"
#include "VcdBound.h"
#include "geometry/Error.h"

namespace grug {

// MemoryBudget.cpp counts a timed run's results with this size.
static_assert(sizeof(RayResult) <= kTimedResultBytes, "update kTimedResultBytes in MemoryBudget.h");

std::string dramTracePathFor(const std::string& path, Scheme s, size_t schemeCount)
{
    if (schemeCount <= 1) return path;
    const std::filesystem::path p(path);
    return (p.parent_path() / (p.stem().string() + "." + schemeName(s) + p.extension().string())).string();
}

namespace {

// The trace's sidecar: what a replay (or another simulator) needs to read it.
nlohmann::json dramTraceSidecar(const DramTraceRecorder& rec, const std::vector<uint64_t>& splitLines,
                                const TimedSpec& spec, const MemoryImage& img, Scheme s)
{
    const DramConfig& d = spec.dram;
    nlohmann::json regions = nlohmann::json::array();
    for (int r = 0; r < kRegionCount; ++r)
        if (img.size(Region(r)))
            regions.push_back(
                {{"region", regionName(Region(r))}, {"base", img.base(Region(r))}, {"bytes", img.size(Region(r))}});
    nlohmann::json j = {
        {"format", "DRAMsim3 trace: 0x<hex byte address> READ <cycle>, one line per burst, sorted by cycle"},
        {"cycle", "arrival at the DRAM, rounded up to the next DRAM clock edge"},
        {"scheme", schemeName(s)},
        {"mode", spec.mode == TimedMode::Lt ? "lt" : "at"},
        {"clock_mhz", d.clockMHz},
        {"clock_ps", d.clockPs()},
        {"channels", d.channels},
        {"banks", d.banks},
        {"bank_groups", d.bankGroups},
        {"row_bytes", d.rowBytes},
        {"burst_bytes", d.burstBytes},
        {"address_mapping", d.addressMapping},
        {"rows", d.rows},
        {"max_request_bytes", rec.maxRequestBytes()},
        {"arrival_offset_mean_ps", rec.arrivalOffsetMeanPs()},
        {"split_lines", splitLines},
        {"lines", rec.lines()},
        {"truncated", rec.truncated()},
        {"regions", regions}};
    if (rec.truncated()) j["cut_cycle"] = rec.cutCycle();
    return j;
}

void writeDramTraces(const std::vector<std::unique_ptr<DramTraceRecorder>>& recs, const std::vector<Scheme>& schemes,
                     const TimedSpec& spec, const MemoryImage& img)
{
    for (size_t i = 0; i < recs.size(); ++i) {
        const std::string path = dramTracePathFor(spec.dramTracePath, schemes[i], schemes.size());
        const DramTraceRecorder::Output out = recs[i]->output();
        writeFileAtomic(path, out.text);
        writeFileAtomic(path + ".json",
                        dramTraceSidecar(*recs[i], out.splitLines, spec, img, schemes[i]).dump(2) + "\n");
        if (recs[i]->truncated())
            std::fprintf(stderr,
                         "grugsim: warning: trace.dram %s stops at DRAM cycle %llu (%.1f ns): trace.max_mb = %.6g "
                         "reached; raise it or narrow trace.time_begin_ns/time_end_ns\n",
                         path.c_str(), (unsigned long long)recs[i]->cutCycle(),
                         double(recs[i]->cutCycle() * recs[i]->clockPs()) * 1e-3,
                         double(spec.dramTraceMaxBytes) * 1e-6);
    }
}

} // namespace

std::vector<TimedSchemeResult> runTimed(const MemoryImage& img, const std::vector<Scheme>& schemes,
                                        const std::vector<Ray>& rays, Query q, const TimedSpec& spec,
                                        double* wallSeconds)
{
    return runTimed(img, schemes, primaryJobs(rays, q), nullptr, spec, wallSeconds);
}

namespace {

using Machines = std::vector<std::unique_ptr<SchemeMachine>>;

// The VCD of every machine, written to its temp name (SystemC adds ".vcd") and watched
// by `bound`; committed or removed by the caller.
class VcdTrace {
public:
    VcdTrace(const TimedSpec& spec, const Machines& machines)
        : m_final(spec.vcdPath), m_tmp(tempPathFor(spec.vcdPath)), m_bound(m_tmp + ".vcd", spec.vcdMaxBytes),
          m_maxMb(spec.vcdMaxMb)
    {
        g_traceWindow = {spec.trace.timeBeginPs, spec.trace.timeEndPs};
        m_file = sc_core::sc_create_vcd_trace_file(m_tmp.c_str());
        m_file->set_time_unit(1, sc_core::SC_PS);
        for (auto& m : machines) m->traceVcd(m_file);
    }
    ~VcdTrace() { discard(); } // a run that failed leaves no half-written trace
    VcdTrace(const VcdTrace&) = delete;
    VcdTrace& operator=(const VcdTrace&) = delete;
    VcdBound* bound() { return &m_bound; }
    // Closes the file and renames it into place; the warning of a stopped trace, or "".
    std::string commit()
    {
        sc_core::sc_close_vcd_trace_file(m_file);
        m_file = nullptr;
        commitFileAtomic(m_tmp + ".vcd", m_final);
        return m_bound.warning(m_final, m_maxMb);
    }
    void discard()
    {
        if (!m_file) return;
        sc_core::sc_close_vcd_trace_file(m_file);
        m_file = nullptr;
        std::remove((m_tmp + ".vcd").c_str());
    }

private:
    std::string m_final, m_tmp;
    VcdBound m_bound;
    double m_maxMb;
    sc_core::sc_trace_file* m_file = nullptr;
};

// Runs the kernel until every ray is done. Every per-window series grows with simulated
// time, which is unknown up front: run up to the time its bound allows, and stop there
// if rays are still running (exit on starvation keeps the end time where sc_start()
// would leave it). False when the bound stopped the run.
bool simulate(const TimedSpec& spec, const Machines& machines, uint64_t& limitPs)
{
    limitPs = spec.maxWindows && spec.windowPs && spec.windowPs <= UINT64_MAX / spec.maxWindows
                  ? spec.maxWindows * spec.windowPs
                  : 0;
    if (!limitPs) {
        sc_core::sc_start();
        return true;
    }
    sc_core::sc_start(sc_core::sc_time::from_value(limitPs), sc_core::SC_EXIT_ON_STARVATION);
    bool finished = true;
    for (const auto& m : machines) finished = finished && m->allRaysFinished();
    if (!finished && sc_core::sc_pending_activity()) return false;
    if (sc_core::sc_pending_activity()) sc_core::sc_start(); // rays done; let trailing activity settle as before
    return true;
}

[[noreturn]] void failWindows(const TimedSpec& spec, const Machines& machines, uint64_t limitPs)
{
    std::ostringstream msg;
    msg << "stats.max_windows = " << spec.maxWindows << ": the run simulated past " << double(limitPs) * 1e-3 << " ns ("
        << spec.maxWindows << " windows of stats.window_ns = " << double(spec.windowPs) * 1e-3
        << ") with rays still running (";
    // How far each scheme got: a scheme whose last ray finished long before the limit
    // is more likely stuck than slow.
    for (size_t i = 0; i < machines.size(); ++i) {
        const SchemeMachine& m = *machines[i];
        uint64_t lastPs = 0;
        for (const RayResult& r : m.results()) lastPs = std::max(lastPs, r.endPs);
        msg << (i ? "; " : "") << m.name() << ": " << m.raysDone() << " of " << m.raysKnown() << " done";
        if (m.raysDone()) msg << ", the last at " << double(lastPs) * 1e-3 << " ns";
    }
    msg << "); set a larger stats.window_ns (or raise stats.max_windows)";
    throw InputError(msg.str());
}

std::vector<TimedSchemeResult> collect(const Machines& machines, const TimedSpec& spec, size_t primaries)
{
    std::vector<TimedSchemeResult> out;
    for (const auto& m : machines) {
        TimedSchemeResult r;
        r.functional = m->functionalStats();
        r.report = m->report();
        r.hits.reserve(m->results().size());
        r.cyclesPerRay.reserve(m->results().size());
        for (const RayResult& rr : m->results()) {
            r.hits.push_back(rr.hit);
            r.cyclesPerRay.push_back(uint32_t((rr.endPs - rr.startPs) / spec.timing.corePeriodPs));
        }
        GRUG_CHECK(m->allRaysFinished(), m->name() << ": the simulation ended with rays unfinished");
        r.jobs = m->takeJobs();
        GRUG_CHECK(r.functional.rays == r.jobs.size() && r.jobs.size() >= primaries, "not every ray finished");
        out.push_back(std::move(r));
    }
    return out;
}

} // namespace

std::vector<TimedSchemeResult> runTimed(const MemoryImage& img, const std::vector<Scheme>& schemes,
                                        const std::vector<RayJob>& jobs, const SecondaryRays* secondary,
                                        const TimedSpec& spec, double* wallSeconds, std::vector<std::string>* warnings)
{
    static bool used = false;
    GRUG_CHECK(!used, "SystemC allows one simulation per process");
    used = true;
    GRUG_CHECK(sc_core::sc_get_time_resolution() == sc_core::sc_time(1.0, sc_core::SC_PS),
               "the models count time in picoseconds: the SystemC time resolution must be 1 ps");
    sc_core::sc_report_handler::set_actions("/IEEE_Std_1666/deprecated", sc_core::SC_DO_NOTHING);
    sc_core::sc_report_handler::set_actions(sc_core::SC_INFO, sc_core::SC_DO_NOTHING);
    Machines machines;
    for (Scheme s : schemes)
        machines.push_back(std::make_unique<SchemeMachine>(schemeName(s), s, spec, img, jobs, secondary));
    std::vector<std::unique_ptr<DramTraceRecorder>> dramTraces;
    if (!spec.dramTracePath.empty())
        for (auto& m : machines) {
            dramTraces.push_back(std::make_unique<DramTraceRecorder>(spec.dram, spec.trace.timeBeginPs,
                                                                     spec.trace.timeEndPs, spec.dramTraceMaxBytes));
            m->dram().recordTo(dramTraces.back().get());
        }
    const std::string label = schemes.size() == 1 ? std::string("simulating ") + schemeName(schemes[0]) : "simulating";
    Progress progress(jobs.size() * schemes.size(), label, spec.quiet, spec.progressIntervalS,
                      !spec.progressLines && ::isatty(2) == 1, stderr);
    progress.setTotal([&machines] { // secondary rays join the queues as rays finish
        uint64_t n = 0;
        for (const auto& m : machines) n += m->jobs().size();
        return n;
    });
    std::unique_ptr<VcdTrace> vcd;
    if (!spec.vcdPath.empty()) vcd = std::make_unique<VcdTrace>(spec, machines);
    std::vector<std::unique_ptr<RunObserver>> observers;
    for (auto& m : machines) {
        observers.push_back(std::make_unique<RunObserver>(m->name(), spec.trace, &progress));
        if (vcd) observers.back()->watchVcd(vcd->bound());
        m->observe(observers.back().get());
    }
    const auto t0 = std::chrono::steady_clock::now();
    uint64_t limitPs = 0;
    if (!simulate(spec, machines, limitPs)) {
        progress.finish();
        if (vcd) vcd->discard();
        failWindows(spec, machines, limitPs);
    }
    if (wallSeconds) *wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    progress.finish();
    if (vcd) {
        const std::string w = vcd->commit();
        if (!w.empty() && warnings) warnings->push_back(w);
    }
    if (!spec.trace.chromePath.empty()) {
        std::vector<const RunObserver*> obs;
        for (const auto& o : observers) obs.push_back(o.get());
        RunObserver::writeChromeTrace(spec.trace.chromePath, obs, "{\"tool\":\"grugsim\"}");
    }
    if (!dramTraces.empty()) writeDramTraces(dramTraces, schemes, spec, img);
    return collect(machines, spec, jobs.size());
}

} // namespace grug
