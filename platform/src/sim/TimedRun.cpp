#include "TimedRun.h"

#include <chrono>

#include "geometry/Error.h"

namespace grug {

std::vector<TimedSchemeResult> runTimed(const MemoryImage& img, const std::vector<Scheme>& schemes,
                                        const std::vector<Ray>& rays, Query q, const TimedSpec& spec,
                                        double* wallSeconds)
{
    static bool used = false;
    GRUG_CHECK(!used, "SystemC allows one simulation per process");
    used = true;
    sc_core::sc_report_handler::set_actions("/IEEE_Std_1666/deprecated", sc_core::SC_DO_NOTHING);
    std::vector<std::unique_ptr<SchemeMachine>> machines;
    for (Scheme s : schemes) machines.push_back(std::make_unique<SchemeMachine>(schemeName(s), s, spec, img, rays, q));
    const auto t0 = std::chrono::steady_clock::now();
    sc_core::sc_start();
    if (wallSeconds) *wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    std::vector<TimedSchemeResult> out;
    for (const auto& m : machines) {
        TimedSchemeResult r;
        r.functional = m->functionalStats();
        r.report = m->report();
        for (const RayResult& rr : m->results()) {
            r.hits.push_back(rr.hit);
            r.cyclesPerRay.push_back(uint32_t((rr.endPs - rr.startPs) / spec.timing.corePeriodPs));
        }
        GRUG_CHECK(r.functional.rays == rays.size(), "not every ray finished");
        out.push_back(std::move(r));
    }
    return out;
}

} // namespace grug
