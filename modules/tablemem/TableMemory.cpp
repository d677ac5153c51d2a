#include "TableMemory.h"

#include <cstring>

namespace grug {

using namespace sc_core;

TableMemory::TableMemory(const sc_module_name& name, const TableMemoryConfig& cfg, const MemoryImage& img,
                         uint32_t units)
    : sc_module(name), tSocket("tSocket"), m_kernel(cfg, units), m_img(img), m_respPeq(this, &TableMemory::respondCb)
{
    tSocket.register_nb_transport_fw(this, &TableMemory::nbFw);
    tSocket.register_b_transport(this, &TableMemory::bTransport);
    if (cfg.inDram) {
        iSocket = std::make_unique<tlm_utils::simple_initiator_socket<TableMemory>>("iSocket");
        iSocket->register_nb_transport_bw(this, &TableMemory::nbBw);
    }
}

void TableMemory::copyData(tlm::tlm_generic_payload& p) const
{
    std::memcpy(p.get_data_ptr(), m_img.atAddress(p.get_address(), p.get_data_length()), p.get_data_length());
    p.set_response_status(tlm::TLM_OK_RESPONSE);
}

tlm::tlm_sync_enum TableMemory::nbFw(int id, tlm::tlm_generic_payload& p, tlm::tlm_phase& ph, sc_time& d)
{
    if (ph != tlm::BEGIN_REQ) return tlm::TLM_COMPLETED;
    TxnInfo& t = info(p);
    t.unit = uint32_t(id);
    const uint64_t arrive = nowPs() + uint64_t(d.value());
    if (m_kernel.config().inDram) {
        // Forward to the interconnect as one more requester; the response returns via nbBw.
        // arrivePs belongs to whichever target holds the payload (the interconnect and
        // the DRAM overwrite it): the lookup's own arrival is kept apart.
        t.tableArrivePs = arrive;
        tlm::tlm_phase fph = tlm::BEGIN_REQ;
        sc_time fd = d;
        (*iSocket)->nb_transport_fw(p, fph, fd);
        ph = tlm::END_REQ;
        return tlm::TLM_UPDATED;
    }
    const uint64_t ready = m_kernel.reserve(arrive, p.get_address(), t.unit);
    copyData(p);
    m_respPeq.notify(p, tlm::BEGIN_RESP, ps(ready - nowPs()));
    ph = tlm::END_REQ;
    return tlm::TLM_UPDATED;
}

tlm::tlm_sync_enum TableMemory::nbBw(tlm::tlm_generic_payload& p, tlm::tlm_phase& ph, sc_time&)
{
    if (ph != tlm::BEGIN_RESP) return tlm::TLM_ACCEPTED;
    const TxnInfo& t = info(p);
    m_kernel.dramLookup(t.unit, nowPs() - t.tableArrivePs);
    m_respPeq.notify(p, tlm::BEGIN_RESP, SC_ZERO_TIME);
    return tlm::TLM_COMPLETED;
}

void TableMemory::respondCb(tlm::tlm_generic_payload& p, const tlm::tlm_phase&)
{
    tlm::tlm_phase ph = tlm::BEGIN_RESP;
    sc_time d = SC_ZERO_TIME;
    tSocket[int(info(p).unit)]->nb_transport_bw(p, ph, d);
}

void TableMemory::bTransport(int id, tlm::tlm_generic_payload& p, sc_time& d)
{
    info(p).unit = uint32_t(id);
    const uint64_t now = nowPs();
    const uint64_t arrive = now + uint64_t(d.value());
    if (m_kernel.config().inDram) {
        (*iSocket)->b_transport(p, d);
        m_kernel.dramLookup(uint32_t(id), nowPs() + uint64_t(d.value()) - arrive);
        return;
    }
    const uint64_t ready = m_kernel.ltReserve(arrive, p.get_address(), uint32_t(id), now);
    copyData(p);
    d = ps(ready - now);
}

} // namespace grug
