// The fixed-latency, fixed-bandwidth pipe; see FixedDram.h.
#include "FixedDram.h"

#include <algorithm>

#include "geometry/Error.h"

namespace grug {

FixedDram::FixedDram(const DramConfig& cfg) : m_cfg(cfg.validated())
{
    GRUG_CHECK(m_cfg.fixedBytesPerSecond > 0, "fixed DRAM without bandwidth");
}

uint64_t fixedSerialisationPs(uint64_t bytesPerSecond, uint32_t bytes)
{
    GRUG_CHECK(bytesPerSecond > 0, "fixed DRAM without bandwidth");
    __extension__ typedef unsigned __int128 Wide;
    const Wide num = Wide(bytes) * 1000000000000ull;
    return uint64_t((num + bytesPerSecond - 1) / bytesPerSecond);
}

void FixedDram::enqueue(const DramRequest& r)
{
    GRUG_CHECK(canAccept(), "enqueue into a full fixed DRAM queue");
    GRUG_CHECK(r.bytes > 0, "empty DRAM request " << r.id);
    GRUG_CHECK(r.arrivalPs >= m_nowPs, "request " << r.id << " arrives at " << r.arrivalPs << ", before " << m_nowPs);
    auto at = std::upper_bound(m_waiting.begin(), m_waiting.end(), r.arrivalPs,
                               [](uint64_t a, const Waiting& w) { return a < w.req.arrivalPs; });
    m_waiting.insert(at, Waiting{r, m_nextSeq++});
}

uint64_t FixedDram::nextStartPs() const
{
    if (m_waiting.empty()) return kNeverPs;
    return std::max(m_pipeFreePs, m_waiting.front().req.arrivalPs);
}

uint64_t FixedDram::nextEventPs() const
{
    uint64_t next = nextStartPs();
    for (const InFlight& f : m_inFlight) next = std::min(next, f.done.finishPs);
    return next;
}

void FixedDram::advanceTo(uint64_t nowPs, std::vector<DramCompletion>& done)
{
    GRUG_CHECK(nowPs >= m_nowPs, "fixed DRAM time moves back from " << m_nowPs << " to " << nowPs);
    for (uint64_t start = nextStartPs(); start <= nowPs; start = nextStartPs()) {
        const Waiting w = m_waiting.front();
        m_waiting.erase(m_waiting.begin());
        const uint64_t ser = serialisationPs(w.req.bytes);
        m_pipeFreePs = start + ser;
        const uint64_t finish = start + ser + m_cfg.fixedLatencyPs;
        m_inFlight.push_back({{w.req.id, w.req.source, w.req.arrivalPs, finish}, w.seq});
        ++m_stats.reads;
        m_stats.bursts += (w.req.bytes + m_cfg.burstBytes - 1) / m_cfg.burstBytes;
        m_stats.bytes += w.req.bytes;
        m_stats.addQueueDelay(start - w.req.arrivalPs);
        m_stats.queueOccupancyPs += start - w.req.arrivalPs;
        m_stats.addLatency(finish - w.req.arrivalPs);
        m_stats.dataBusBusyPs += ser;
    }
    m_nowPs = nowPs;
    // FIFO with one latency: finishes come in start order.
    size_t n = 0;
    while (n < m_inFlight.size() && m_inFlight[n].done.finishPs <= nowPs) done.push_back(m_inFlight[n++].done);
    m_inFlight.erase(m_inFlight.begin(), m_inFlight.begin() + std::ptrdiff_t(n));
}

} // namespace grug
