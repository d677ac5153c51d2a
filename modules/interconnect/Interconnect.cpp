#include "Interconnect.h"

#include <algorithm>

#include "Sequencer.h"

namespace grug {

using namespace sc_core;

Interconnect::Interconnect(const sc_module_name& name, const InterconnectConfig& cfg, uint32_t requesters)
    : sc_module(name), tSocket("tSocket"), iSocket("iSocket"), m_cfg(cfg), m_queues(requesters),
      m_downPeq(this, &Interconnect::downstreamCb), m_upPeq(this, &Interconnect::upstreamCb),
      m_reqOcc(cfg.windowPs), m_respOcc(cfg.windowPs), m_perRequester(requesters, 0)
{
    tSocket.register_nb_transport_fw(this, &Interconnect::nbFw);
    tSocket.register_b_transport(this, &Interconnect::bTransport);
    iSocket.register_nb_transport_bw(this, &Interconnect::nbBw);
    m_arbDecision = Sequencer::get().add(Sequencer::kArbiter, [this] { arbitrateMethod(); });
    m_respDecision = Sequencer::get().add(Sequencer::kResponder, [this] { respondMethod(); });
}

uint64_t Interconnect::respCycles(const tlm::tlm_generic_payload& p) const
{
    return (p.get_data_length() + m_cfg.bytesPerCycle - 1) / m_cfg.bytesPerCycle;
}

tlm::tlm_sync_enum Interconnect::nbFw(int id, tlm::tlm_generic_payload& p, tlm::tlm_phase& ph, sc_time& d)
{
    if (ph != tlm::BEGIN_REQ) return tlm::TLM_COMPLETED;
    TxnInfo& t = info(p);
    t.requester = uint32_t(id);
    t.arrivePs = nowPs() + uint64_t(d.value());
    m_queues[size_t(id)].push_back(&p);
    m_reqOcc.change(nowPs(), +1);
    traceSet(reqQueueDepth, int(m_reqOcc.level()));
    Sequencer::get().at(m_arbDecision, t.arrivePs);
    ph = tlm::END_REQ;
    return tlm::TLM_UPDATED;
}

void Interconnect::arbitrateMethod()
{
    const uint64_t now = nowPs();
    if (now < m_reqFreePs) {
        Sequencer::get().at(m_arbDecision, m_reqFreePs);
        return;
    }
    const uint32_t n = uint32_t(m_queues.size());
    for (uint32_t k = 0; k < n; ++k) {
        const uint32_t i = m_cfg.roundRobin ? (m_next + k) % n : k;
        auto& q = m_queues[i];
        if (q.empty() || info(*q.front()).arrivePs > now) continue;
        tlm::tlm_generic_payload* p = q.front();
        q.pop_front();
        m_reqOcc.change(now, -1);
        traceSet(reqQueueDepth, int(m_reqOcc.level()));
        m_reqWait.add(now - info(*p).arrivePs, m_cfg.periodPs);
        m_next = (i + 1) % n;
        m_reqFreePs = now + m_cfg.periodPs;
        ++m_requests;
        ++m_perRequester[i];
        sc_time delay = ps(uint64_t(m_cfg.latencyCycles) * m_cfg.periodPs);
        m_downPeq.notify(*p, tlm::BEGIN_REQ, delay);
        break;
    }
    // Sleep until the request channel is free and the earliest queued request has arrived.
    uint64_t arrive = UINT64_MAX;
    for (const auto& q : m_queues)
        if (!q.empty()) arrive = std::min(arrive, info(*q.front()).arrivePs);
    if (arrive != UINT64_MAX) Sequencer::get().at(m_arbDecision, std::max<uint64_t>({m_reqFreePs, arrive, now + 1}));
}

void Interconnect::downstreamCb(tlm::tlm_generic_payload& p, const tlm::tlm_phase&)
{
    tlm::tlm_phase ph = tlm::BEGIN_REQ;
    sc_time d = SC_ZERO_TIME;
    info(p).issuePs = nowPs();
    iSocket->nb_transport_fw(p, ph, d); // the memory accepts into its own queue
}

tlm::tlm_sync_enum Interconnect::nbBw(tlm::tlm_generic_payload& p, tlm::tlm_phase& ph, sc_time&)
{
    if (ph != tlm::BEGIN_RESP) return tlm::TLM_ACCEPTED;
    info(p).arrivePs = nowPs();
    m_respQueue.push_back(&p);
    m_respOcc.change(nowPs(), +1);
    Sequencer::get().now(m_respDecision);
    return tlm::TLM_COMPLETED;
}

void Interconnect::respondMethod()
{
    const uint64_t now = nowPs();
    if (m_respQueue.empty()) return;
    if (now < m_respFreePs) {
        Sequencer::get().at(m_respDecision, m_respFreePs);
        return;
    }
    tlm::tlm_generic_payload* p = m_respQueue.front();
    m_respQueue.pop_front();
    m_respOcc.change(now, -1);
    m_respWait.add(now - info(*p).arrivePs, m_cfg.periodPs);
    const uint64_t busy = respCycles(*p) * m_cfg.periodPs;
    m_respFreePs = now + busy;
    m_respBusyPs += busy;
    m_bytes += p->get_data_length();
    m_upPeq.notify(*p, tlm::BEGIN_RESP, ps(busy + uint64_t(m_cfg.latencyCycles) * m_cfg.periodPs));
    if (!m_respQueue.empty()) Sequencer::get().at(m_respDecision, now + busy);
}

void Interconnect::upstreamCb(tlm::tlm_generic_payload& p, const tlm::tlm_phase&)
{
    tlm::tlm_phase ph = tlm::BEGIN_RESP;
    sc_time d = SC_ZERO_TIME;
    tSocket[int(info(p).requester)]->nb_transport_bw(p, ph, d);
}

void Interconnect::bTransport(int id, tlm::tlm_generic_payload& p, sc_time& d)
{
    info(p).requester = uint32_t(id);
    const uint64_t lat = uint64_t(m_cfg.latencyCycles) * m_cfg.periodPs;
    const uint64_t now = nowPs(); // the kernel's time does not move inside b_transport
    uint64_t t = now + uint64_t(d.value());
    if (m_cfg.ltContention) {
        m_reqCal.prune(now);
        const uint64_t start = m_reqCal.reserve(t, m_cfg.periodPs);
        m_reqWait.add(start - t, m_cfg.periodPs);
        t = start;
    }
    ++m_requests;
    ++m_perRequester[size_t(id)];
    t += lat;
    d = ps(t - now);
    iSocket->b_transport(p, d);
    t = now + uint64_t(d.value());
    const uint64_t busy = respCycles(p) * m_cfg.periodPs;
    if (m_cfg.ltContention) {
        m_respCal.prune(now);
        const uint64_t start = m_respCal.reserve(t, busy);
        m_respWait.add(start - t, m_cfg.periodPs);
        t = start;
    }
    m_respBusyPs += busy;
    m_bytes += p.get_data_length();
    t += busy + lat;
    d = ps(t - now);
}

nlohmann::json Interconnect::stats(uint64_t endPs) const
{
    const double seconds = double(endPs) * 1e-12;
    const double peak = double(m_cfg.bytesPerCycle) / (double(m_cfg.periodPs) * 1e-12);
    const double gbps = seconds > 0 ? double(m_bytes) / seconds * 1e-9 : 0.0;
    return {{"requests", m_requests},
            {"bytes", m_bytes},
            {"bandwidth_gbps", gbps},
            {"peak_gbps", peak * 1e-9},
            {"utilisation", endPs ? double(m_respBusyPs) / double(endPs) : 0.0},
            {"request_wait", m_reqWait.json()},
            {"response_wait", m_respWait.json()},
            {"request_queue_mean", m_reqOcc.mean(endPs)},
            {"request_queue_max", m_reqOcc.max()},
            {"response_queue_mean", m_respOcc.mean(endPs)},
            {"request_queue_series", m_reqOcc.windows()},
            {"response_queue_series", m_respOcc.windows()},
            {"requests_per_requester", m_perRequester}};
}

} // namespace grug
