#include "TableMemory.h"

#include <algorithm>
#include <cstring>

namespace grug {

using namespace sc_core;

TableMemory::TableMemory(const sc_module_name& name, const TableMemoryConfig& cfg, const MemoryImage& img,
                         uint32_t units)
    : sc_module(name), tSocket("tSocket"), m_cfg(cfg), m_img(img),
      m_bankFreePs(cfg.banks, 0), m_portFreePs(cfg.ports, 0), m_bankCal(cfg.banks), m_portCal(cfg.ports), m_respPeq(this, &TableMemory::respondCb),
      m_waitPerUnit(units), m_perBank(cfg.banks, 0)
{
    tSocket.register_nb_transport_fw(this, &TableMemory::nbFw);
    tSocket.register_b_transport(this, &TableMemory::bTransport);
    if (cfg.inDram) {
        iSocket = std::make_unique<tlm_utils::simple_initiator_socket<TableMemory>>("iSocket");
        iSocket->register_nb_transport_bw(this, &TableMemory::nbBw);
    }
}

uint64_t TableMemory::reserve(uint64_t arrivePs, uint64_t addr, uint32_t unit)
{
    const uint64_t period = m_cfg.periodPs;
    const uint64_t t = (arrivePs + period - 1) / period * period; // accesses start on clock edges
    const uint32_t bank = uint32_t((addr / kHashEntryBytes) % m_cfg.banks);
    auto port = std::min_element(m_portFreePs.begin(), m_portFreePs.end());
    const uint64_t start = std::max({t, m_bankFreePs[bank], *port});
    if (m_bankFreePs[bank] > t) ++m_bankConflicts;
    m_bankFreePs[bank] = start + period;
    *port = start + period;
    ++m_accesses;
    ++m_perBank[bank];
    m_wait.add(start - arrivePs, period);
    m_waitPerUnit[unit].add(start - arrivePs, period);
    return start + uint64_t(m_cfg.latencyCycles) * period;
}

uint64_t TableMemory::reserveLt(uint64_t arrivePs, uint64_t addr, uint32_t unit)
{
    const uint64_t period = m_cfg.periodPs;
    const uint64_t t = (arrivePs + period - 1) / period * period;
    const uint32_t bank = uint32_t((addr / kHashEntryBytes) % m_cfg.banks);
    Calendar& b = m_bankCal[bank];
    b.prune(nowPs());
    // The earliest cycle at which both the bank and some port are free.
    uint64_t start = t;
    size_t port = 0;
    for (int guard = 0; guard < 1 << 20; ++guard) {
        start = b.earliest(start, period);
        uint64_t best = UINT64_MAX;
        for (size_t p = 0; p < m_portCal.size(); ++p) {
            m_portCal[p].prune(nowPs());
            const uint64_t s = m_portCal[p].earliest(start, period);
            if (s < best) {
                best = s;
                port = p;
            }
        }
        if (best == start) break;
        start = best;
    }
    if (start > t) ++m_bankConflicts;
    b.book(start, period);
    m_portCal[port].book(start, period);
    ++m_accesses;
    ++m_perBank[bank];
    m_wait.add(start - arrivePs, period);
    m_waitPerUnit[unit].add(start - arrivePs, period);
    return start + uint64_t(m_cfg.latencyCycles) * period;
}

tlm::tlm_sync_enum TableMemory::nbFw(int id, tlm::tlm_generic_payload& p, tlm::tlm_phase& ph, sc_time& d)
{
    if (ph != tlm::BEGIN_REQ) return tlm::TLM_COMPLETED;
    TxnInfo& t = info(p);
    t.unit = uint32_t(id);
    const uint64_t arrive = nowPs() + uint64_t(d.value());
    if (m_cfg.inDram) {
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
    const uint64_t ready = reserve(arrive, p.get_address(), t.unit);
    std::memcpy(p.get_data_ptr(), m_img.atAddress(p.get_address(), p.get_data_length()), p.get_data_length());
    p.set_response_status(tlm::TLM_OK_RESPONSE);
    m_respPeq.notify(p, tlm::BEGIN_RESP, ps(ready - nowPs()));
    ph = tlm::END_REQ;
    return tlm::TLM_UPDATED;
}

tlm::tlm_sync_enum TableMemory::nbBw(tlm::tlm_generic_payload& p, tlm::tlm_phase& ph, sc_time&)
{
    if (ph != tlm::BEGIN_RESP) return tlm::TLM_ACCEPTED;
    TxnInfo& t = info(p);
    ++m_accesses;
    m_wait.add(nowPs() - t.tableArrivePs, m_cfg.periodPs);
    m_waitPerUnit[t.unit].add(nowPs() - t.tableArrivePs, m_cfg.periodPs);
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
    const uint64_t arrive = nowPs() + uint64_t(d.value());
    if (m_cfg.inDram) {
        (*iSocket)->b_transport(p, d);
        ++m_accesses;
        const uint64_t done = nowPs() + uint64_t(d.value());
        m_wait.add(done - arrive, m_cfg.periodPs);
        m_waitPerUnit[size_t(id)].add(done - arrive, m_cfg.periodPs);
        return;
    }
    const uint64_t ready = reserveLt(arrive, p.get_address(), uint32_t(id));
    std::memcpy(p.get_data_ptr(), m_img.atAddress(p.get_address(), p.get_data_length()), p.get_data_length());
    p.set_response_status(tlm::TLM_OK_RESPONSE);
    d = ps(ready - nowPs());
}

nlohmann::json TableMemory::stats(uint64_t endPs) const
{
    nlohmann::json perUnit = nlohmann::json::array();
    for (const auto& w : m_waitPerUnit) perUnit.push_back(w.json());
    (void)endPs;
    return {{"organisation", m_cfg.inDram ? "dram" : "sram"},
            {"accesses", m_accesses},
            {"bank_conflicts", m_bankConflicts},
            {"accesses_per_bank", m_perBank},
            {"wait", m_wait.json()},
            {"wait_per_unit", perUnit}};
}

} // namespace grug
