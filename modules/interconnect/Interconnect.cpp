#include "Interconnect.h"

#include "Sequencer.h"

namespace grug {

using namespace sc_core;

namespace {

// The kernel's token for a payload is its address.
uint64_t tokenOf(tlm::tlm_generic_payload& p)
{
    return uint64_t(reinterpret_cast<uintptr_t>(&p));
}
tlm::tlm_generic_payload& payloadOf(uint64_t token)
{
    return *reinterpret_cast<tlm::tlm_generic_payload*>(uintptr_t(token));
}

} // namespace

Interconnect::Interconnect(const sc_module_name& name, const InterconnectConfig& cfg, uint32_t requesters)
    : sc_module(name), tSocket("tSocket"), iSocket("iSocket"), m_kernel(cfg, requesters),
      m_downPeq(this, &Interconnect::downstreamCb), m_upPeq(this, &Interconnect::upstreamCb)
{
    tSocket.register_nb_transport_fw(this, &Interconnect::nbFw);
    tSocket.register_b_transport(this, &Interconnect::bTransport);
    iSocket.register_nb_transport_bw(this, &Interconnect::nbBw);
    m_arbDecision = Sequencer::get().add(Sequencer::kArbiter, [this] { arbitrateMethod(); });
    m_respDecision = Sequencer::get().add(Sequencer::kResponder, [this] { respondMethod(); });
}

tlm::tlm_sync_enum Interconnect::nbFw(int id, tlm::tlm_generic_payload& p, tlm::tlm_phase& ph, sc_time& d)
{
    if (ph != tlm::BEGIN_REQ) return tlm::TLM_COMPLETED;
    TxnInfo& t = info(p);
    t.requester = uint32_t(id);
    t.arrivePs = nowPs() + uint64_t(d.value());
    m_kernel.request(t.requester, tokenOf(p), nowPs(), t.arrivePs);
    traceSet(reqQueueDepth, int(m_kernel.requestQueueLevel()));
    Sequencer::get().at(m_arbDecision, t.arrivePs);
    ph = tlm::END_REQ;
    return tlm::TLM_UPDATED;
}

void Interconnect::arbitrateMethod()
{
    const uint64_t now = nowPs();
    const InterconnectKernel::Grant g = m_kernel.arbitrate(now);
    if (g.granted) {
        traceSet(reqQueueDepth, int(m_kernel.requestQueueLevel()));
        m_downPeq.notify(payloadOf(g.token), tlm::BEGIN_REQ, ps(g.deliverPs - now));
    }
    if (g.wakePs != InterconnectKernel::kNever) Sequencer::get().at(m_arbDecision, g.wakePs);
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
    m_kernel.response(tokenOf(p), p.get_data_length(), nowPs());
    Sequencer::get().now(m_respDecision);
    return tlm::TLM_COMPLETED;
}

void Interconnect::respondMethod()
{
    const uint64_t now = nowPs();
    const InterconnectKernel::Send s = m_kernel.respond(now);
    if (s.sent) m_upPeq.notify(payloadOf(s.token), tlm::BEGIN_RESP, ps(s.deliverPs - now));
    if (s.wakePs != InterconnectKernel::kNever) Sequencer::get().at(m_respDecision, s.wakePs);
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
    const uint64_t now = nowPs(); // the kernel's time does not move inside b_transport
    d = ps(m_kernel.ltRequest(uint32_t(id), now, now + uint64_t(d.value())) - now);
    iSocket->b_transport(p, d);
    d = ps(m_kernel.ltResponse(p.get_data_length(), now, now + uint64_t(d.value())) - now);
}

} // namespace grug
