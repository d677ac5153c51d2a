#include "TimedRun.h"

#include <chrono>
#include <cstdio>
#include <sstream>

#include "AtomicFile.h"
#include "MemoryBudget.h"
#include "Progress.h"
#include "geometry/Error.h"

namespace grug {

// MemoryBudget.cpp counts a timed run's results with this size.
static_assert(sizeof(RayResult) <= kTimedResultBytes, "update kTimedResultBytes in MemoryBudget.h");

std::vector<TimedSchemeResult> runTimed(const MemoryImage& img, const std::vector<Scheme>& schemes,
                                        const std::vector<Ray>& rays, Query q, const TimedSpec& spec,
                                        double* wallSeconds)
{
    return runTimed(img, schemes, primaryJobs(rays, q), nullptr, spec, wallSeconds);
}

std::vector<TimedSchemeResult> runTimed(const MemoryImage& img, const std::vector<Scheme>& schemes,
                                        const std::vector<RayJob>& jobs, const SecondaryRays* secondary,
                                        const TimedSpec& spec, double* wallSeconds)
{
    static bool used = false;
    GRUG_CHECK(!used, "SystemC allows one simulation per process");
    used = true;
    GRUG_CHECK(sc_core::sc_get_time_resolution() == sc_core::sc_time(1.0, sc_core::SC_PS),
               "the models count time in picoseconds: the SystemC time resolution must be 1 ps");
    sc_core::sc_report_handler::set_actions("/IEEE_Std_1666/deprecated", sc_core::SC_DO_NOTHING);
    sc_core::sc_report_handler::set_actions(sc_core::SC_INFO, sc_core::SC_DO_NOTHING);
    std::vector<std::unique_ptr<SchemeMachine>> machines;
    for (Scheme s : schemes) machines.push_back(std::make_unique<SchemeMachine>(schemeName(s), s, spec, img, jobs, secondary));
    Progress progress(jobs.size() * schemes.size(), "simulating", spec.quiet);
    std::vector<std::unique_ptr<RunObserver>> observers;
    for (auto& m : machines) {
        observers.push_back(std::make_unique<RunObserver>(m->name(), spec.trace, &progress));
        m->observe(observers.back().get());
    }
    sc_core::sc_trace_file* vcd = nullptr;
    const std::string vcdTmp = spec.vcdPath.empty() ? "" : tempPathFor(spec.vcdPath);
    if (!spec.vcdPath.empty()) {
        g_traceWindow = {spec.trace.timeBeginPs, spec.trace.timeEndPs};
        vcd = sc_core::sc_create_vcd_trace_file(vcdTmp.c_str());
        vcd->set_time_unit(1, sc_core::SC_PS);
        for (auto& m : machines) m->traceVcd(vcd);
    }
    const auto t0 = std::chrono::steady_clock::now();
    // Every per-window series grows with simulated time, which is unknown up front:
    // run up to the time its bound allows, and stop there if rays are still running.
    // (Exit on starvation keeps the end time where sc_start() would leave it.)
    const uint64_t limitPs = spec.maxWindows && spec.windowPs && spec.windowPs <= UINT64_MAX / spec.maxWindows
                                 ? spec.maxWindows * spec.windowPs
                                 : 0;
    if (limitPs) {
        sc_core::sc_start(sc_core::sc_time::from_value(limitPs), sc_core::SC_EXIT_ON_STARVATION);
        bool finished = true;
        for (const auto& m : machines) finished = finished && m->allRaysFinished();
        if (!finished && sc_core::sc_pending_activity()) {
            progress.finish();
            if (vcd) {
                sc_core::sc_close_vcd_trace_file(vcd);
                std::remove((vcdTmp + ".vcd").c_str());
            }
            std::ostringstream msg;
            msg << "stats.max_windows = " << spec.maxWindows << ": the run simulated past "
                << double(limitPs) * 1e-3 << " ns (" << spec.maxWindows << " windows of stats.window_ns = "
                << double(spec.windowPs) * 1e-3 << ") with rays still running; set a larger stats.window_ns "
                << "(or raise stats.max_windows)";
            throw InputError(msg.str());
        }
        if (sc_core::sc_pending_activity()) sc_core::sc_start(); // rays done; let trailing activity settle as before
    } else {
        sc_core::sc_start();
    }
    if (wallSeconds) *wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    progress.finish();
    if (vcd) {
        sc_core::sc_close_vcd_trace_file(vcd);
        commitFileAtomic(vcdTmp + ".vcd", spec.vcdPath);
    }
    if (!spec.trace.chromePath.empty()) {
        std::vector<const RunObserver*> obs;
        for (const auto& o : observers) obs.push_back(o.get());
        RunObserver::writeChromeTrace(spec.trace.chromePath, obs, "{\"tool\":\"grugsim\"}");
    }

    std::vector<TimedSchemeResult> out;
    for (const auto& m : machines) {
        TimedSchemeResult r;
        r.functional = m->functionalStats();
        r.report = m->report();
        for (const RayResult& rr : m->results()) {
            r.hits.push_back(rr.hit);
            r.cyclesPerRay.push_back(uint32_t((rr.endPs - rr.startPs) / spec.timing.corePeriodPs));
        }
        r.jobs = m->jobs();
        GRUG_CHECK(m->allRaysFinished(), m->name() << ": the simulation ended with rays unfinished");
        GRUG_CHECK(r.functional.rays == r.jobs.size() && r.jobs.size() >= jobs.size(), "not every ray finished");
        out.push_back(std::move(r));
    }
    return out;
}

} // namespace grug
