#include "TableKernel.h"

#include <algorithm>

#include "accel/GrugBuilder.h"

namespace grug {

TableKernel::TableKernel(const TableMemoryConfig& cfg, uint32_t units)
    : m_cfg(cfg), m_bankFreePs(cfg.banks, 0), m_portFreePs(cfg.ports, 0), m_bankCal(cfg.banks), m_portCal(cfg.ports),
      m_waitPerUnit(units), m_perBank(cfg.banks, 0)
{
}

uint32_t TableKernel::bankOf(uint64_t addr) const
{
    return uint32_t((addr / kHashEntryBytes) % m_cfg.banks);
}

uint64_t TableKernel::start(uint32_t bank, uint32_t unit, uint64_t arrivePs, uint64_t startPs, bool conflict)
{
    if (conflict) ++m_bankConflicts;
    ++m_accesses;
    ++m_perBank[bank];
    m_wait.add(startPs - arrivePs, m_cfg.periodPs);
    m_waitPerUnit[unit].add(startPs - arrivePs, m_cfg.periodPs);
    return readyPs(startPs);
}

uint64_t TableKernel::reserve(uint64_t arrivePs, uint64_t addr, uint32_t unit)
{
    const uint64_t t = clockEdgePs(arrivePs);
    const uint32_t bank = bankOf(addr);
    const uint64_t ready = std::max(t, m_bankFreePs[bank]);
    // Best fit: of the ports free by the time the bank is, the one that freed last, so
    // the ports that freed earlier stay free for a later access that can start
    // sooner (the earliest-free port, taken by an access waiting for its bank, would
    // idle meanwhile); only when none is free by then, the one that frees first.
    auto port = m_portFreePs.end();
    for (auto it = m_portFreePs.begin(); it != m_portFreePs.end(); ++it)
        if (*it <= ready && (port == m_portFreePs.end() || *it > *port)) port = it;
    if (port == m_portFreePs.end()) port = std::min_element(m_portFreePs.begin(), m_portFreePs.end());
    const uint64_t s = std::max(ready, *port);
    const bool conflict = m_bankFreePs[bank] > t;
    m_bankFreePs[bank] = s + m_cfg.periodPs;
    *port = s + m_cfg.periodPs;
    return start(bank, unit, arrivePs, s, conflict);
}

uint64_t TableKernel::ltEarliest(const Calendar& bank, uint64_t t, size_t& port) const
{
    const uint64_t period = m_cfg.periodPs;
    uint64_t s = t;
    for (int guard = 0; guard < 1 << 20; ++guard) {
        s = bank.earliest(s, period);
        uint64_t best = UINT64_MAX;
        for (size_t p = 0; p < m_portCal.size(); ++p) {
            const uint64_t e = m_portCal[p].earliest(s, period);
            if (e < best) {
                best = e;
                port = p;
            }
        }
        if (best == s) break;
        s = best;
    }
    return s;
}

uint64_t TableKernel::ltReserve(uint64_t arrivePs, uint64_t addr, uint32_t unit, uint64_t nowPs)
{
    const uint64_t t = clockEdgePs(arrivePs);
    const uint32_t bank = bankOf(addr);
    Calendar& b = m_bankCal[bank];
    b.prune(nowPs);
    for (Calendar& p : m_portCal) p.prune(nowPs);
    size_t port = 0;
    const uint64_t s = ltEarliest(b, t, port);
    b.book(s, m_cfg.periodPs);
    m_portCal[port].book(s, m_cfg.periodPs);
    return start(bank, unit, arrivePs, s, s > t);
}

void TableKernel::dramLookup(uint32_t unit, uint64_t waitPs)
{
    ++m_accesses;
    m_wait.add(waitPs, m_cfg.periodPs);
    m_waitPerUnit[unit].add(waitPs, m_cfg.periodPs);
}

TableMemoryReport TableKernel::report() const
{
    TableMemoryReport r;
    r.organisation = m_cfg.inDram ? "dram" : "sram";
    r.accesses = m_accesses;
    r.bankConflicts = m_bankConflicts;
    r.accessesPerBank = m_perBank;
    r.wait = m_wait.report();
    for (const auto& w : m_waitPerUnit) r.waitPerUnit.push_back(w.report());
    return r;
}

} // namespace grug
