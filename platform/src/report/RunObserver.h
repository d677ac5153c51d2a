// Watches the cores of a timed run: drives the progress bar and records a
// Chrome trace-event file (viewable in Perfetto) for a window of rays and time:
// one track per core slot with each ray and each memory read, and the DDA of
// each GrUG unit.
#pragma once

#include <string>
#include <vector>

#include "CoreEngine.h"
#include "Progress.h"
#include "VcdBound.h"

namespace grug {

struct TraceWindowSpec {
    std::string chromePath; // "" = no Chrome trace
    uint64_t rayBegin = 0, rayEnd = 0;
    uint64_t timeBeginPs = 0, timeEndPs = UINT64_MAX;
};

class RunObserver : public EngineSink {
public:
    RunObserver(const std::string& scheme, const TraceWindowSpec& w, Progress* progress);
    // Polls the VCD's size bound on every read and finished ray.
    void watchVcd(VcdBound* bound) { m_vcd = bound; }
    void memory(uint32_t core, uint32_t slot, uint32_t ray, const MemRequest& r, uint64_t issuePs,
                uint64_t respPs) override;
    void dda(uint32_t core, uint32_t ray, uint64_t startPs, uint64_t endPs) override;
    void rayDone(uint32_t core, uint32_t slot, uint32_t ray, uint64_t startPs, uint64_t endPs, bool hit) override;
    // Trace events of this observer, as JSON objects without the enclosing array.
    const std::vector<std::string>& events() const { return m_events; }
    static void writeChromeTrace(const std::string& path, const std::vector<const RunObserver*>& observers,
                                 const std::string& header);

private:
    bool inWindow(uint32_t ray, uint64_t startPs, uint64_t endPs) const
    {
        return ray >= m_w.rayBegin && ray < m_w.rayEnd && endPs >= m_w.timeBeginPs && startPs <= m_w.timeEndPs;
    }
    std::string m_scheme;
    TraceWindowSpec m_w;
    Progress* m_progress;
    VcdBound* m_vcd = nullptr;
    std::vector<std::string> m_events;
    size_t m_limit = 2000000; // events kept at most, whatever the window says
};

} // namespace grug
