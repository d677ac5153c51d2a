#include "InterconnectKernel.h"

#include <algorithm>

namespace grug {

InterconnectKernel::InterconnectKernel(const InterconnectConfig& cfg, uint32_t requesters)
    : m_cfg(cfg), m_queues(requesters), m_reqCal(cfg.periodPs), m_respCal(cfg.periodPs), m_reqOcc(cfg.windowPs),
      m_respOcc(cfg.windowPs), m_perRequester(requesters, 0)
{
}

void InterconnectKernel::countGrant(uint32_t requester)
{
    ++m_requests;
    ++m_perRequester[requester];
}

uint64_t InterconnectKernel::countResponse(uint64_t bytes)
{
    const uint64_t busy = responseBusyPs(bytes);
    m_respBusyPs += busy;
    m_bytes += bytes;
    return busy;
}

void InterconnectKernel::request(uint32_t requester, uint64_t token, uint64_t nowPs, uint64_t arrivePs)
{
    m_queues[requester].push_back({token, arrivePs, 0});
    m_reqOcc.change(nowPs, +1);
}

int InterconnectKernel::pickHead(uint64_t nowPs) const
{
    const uint32_t n = uint32_t(m_queues.size());
    for (uint32_t k = 0; k < n; ++k) {
        const uint32_t i = m_cfg.roundRobin ? (m_next + k) % n : k;
        const auto& q = m_queues[i];
        if (!q.empty() && q.front().arrivePs <= nowPs) return int(i);
    }
    return -1;
}

InterconnectKernel::Grant InterconnectKernel::arbitrate(uint64_t nowPs)
{
    Grant g;
    if (nowPs < m_reqFreePs) {
        g.wakePs = m_reqFreePs;
        return g;
    }
    if (const int i = pickHead(nowPs); i >= 0) {
        auto& q = m_queues[size_t(i)];
        const Queued r = q.front();
        q.pop_front();
        m_reqOcc.change(nowPs, -1);
        m_reqWait.add(nowPs - r.arrivePs, m_cfg.periodPs);
        m_next = (uint32_t(i) + 1) % uint32_t(m_queues.size());
        m_reqFreePs = nowPs + requestSlotPs();
        countGrant(uint32_t(i));
        g = {true, r.token, uint32_t(i), nowPs + latencyPs(), kNever};
    }
    // Next: when the request channel is free and the earliest queued request has arrived.
    uint64_t arrive = kNever;
    for (const auto& q : m_queues)
        if (!q.empty()) arrive = std::min(arrive, q.front().arrivePs);
    if (arrive != kNever) g.wakePs = std::max<uint64_t>({m_reqFreePs, arrive, nowPs + 1});
    return g;
}

void InterconnectKernel::response(uint64_t token, uint64_t bytes, uint64_t nowPs)
{
    m_respQueue.push_back({token, nowPs, bytes});
    m_respOcc.change(nowPs, +1);
}

InterconnectKernel::Send InterconnectKernel::respond(uint64_t nowPs)
{
    Send s;
    if (m_respQueue.empty()) return s;
    if (nowPs < m_respFreePs) {
        s.wakePs = m_respFreePs;
        return s;
    }
    const Queued r = m_respQueue.front();
    m_respQueue.pop_front();
    m_respOcc.change(nowPs, -1);
    m_respWait.add(nowPs - r.arrivePs, m_cfg.periodPs);
    const uint64_t busy = countResponse(r.bytes);
    m_respFreePs = nowPs + busy;
    s = {true, r.token, nowPs + busy + latencyPs(), m_respQueue.empty() ? kNever : nowPs + busy};
    return s;
}

uint64_t InterconnectKernel::ltRequest(uint32_t requester, uint64_t nowPs, uint64_t tPs)
{
    if (m_cfg.ltContention) {
        m_reqCal.prune(nowPs);
        const uint64_t start = m_reqCal.reserve(alignUp(tPs), requestSlotPs());
        m_reqWait.add(start - tPs, m_cfg.periodPs);
        tPs = start;
    }
    countGrant(requester);
    return tPs + latencyPs();
}

uint64_t InterconnectKernel::ltResponse(uint64_t bytes, uint64_t nowPs, uint64_t tPs)
{
    const uint64_t busy = responseBusyPs(bytes);
    if (m_cfg.ltContention) {
        m_respCal.prune(nowPs);
        const uint64_t start = m_respCal.reserve(alignUp(tPs), busy);
        m_respWait.add(start - tPs, m_cfg.periodPs);
        tPs = start;
    }
    countResponse(bytes);
    return tPs + busy + latencyPs();
}

InterconnectReport InterconnectKernel::report(uint64_t endPs) const
{
    const double seconds = double(endPs) * 1e-12;
    const double peak = double(m_cfg.bytesPerCycle) / (double(m_cfg.periodPs) * 1e-12);
    InterconnectReport r;
    r.requests = m_requests;
    r.bytes = m_bytes;
    r.bandwidthGbps = seconds > 0 ? double(m_bytes) / seconds * 1e-9 : 0.0;
    r.peakGbps = peak * 1e-9;
    r.utilisation = endPs ? double(m_respBusyPs) / double(endPs) : 0.0;
    r.requestWait = m_reqWait.report();
    r.responseWait = m_respWait.report();
    r.requestQueueMean = m_reqOcc.mean(endPs);
    r.requestQueueMax = m_reqOcc.max();
    r.responseQueueMean = m_respOcc.mean(endPs);
    r.requestQueueSeries = m_reqOcc.windows();
    r.responseQueueSeries = m_respOcc.windows();
    r.requestsPerRequester = m_perRequester;
    return r;
}

} // namespace grug
