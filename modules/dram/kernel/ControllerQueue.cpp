// The loosely-timed DRAM's controller queue; see ControllerQueue.h.
#include "ControllerQueue.h"

#include <algorithm>

#include "geometry/Error.h"

namespace grug {

uint64_t ControllerQueue::scan(uint64_t t)
{
    const auto exitAfter = [&](uint64_t tau) {
        return std::upper_bound(m_exits.begin() + long(m_exitHead), m_exits.end(), tau);
    };
    const auto entryAfter = [&](uint64_t tau) {
        return std::upper_bound(m_entries.begin() + long(m_entryHead), m_entries.end(), tau);
    };
    uint64_t tau = m_full.endAt(t);
    auto ex = exitAfter(tau);
    auto en = entryAfter(tau);
    for (;;) {
        if (size_t(m_exits.end() - ex) - size_t(m_entries.end() - en) < m_depth) {
            m_full.add(t, tau);
            return tau;
        }
        tau = *ex; // a full queue holds a request that leaves after tau
        const uint64_t known = m_full.endAt(tau);
        if (known != tau) {
            tau = known;
            ex = exitAfter(tau);
            en = entryAfter(tau);
            continue;
        }
        while (ex != m_exits.end() && *ex <= tau) ++ex;
        while (en != m_entries.end() && *en <= tau) ++en;
    }
}

void ControllerQueue::add(uint64_t entry, uint64_t exit)
{
    GRUG_CHECK(entry <= exit, "DRAM queue entry at " << entry << " after its exit at " << exit);
    m_exits.insert(std::upper_bound(m_exits.begin() + long(m_exitHead), m_exits.end(), exit), exit);
    m_entries.insert(std::upper_bound(m_entries.begin() + long(m_entryHead), m_entries.end(), entry), entry);
}

void ControllerQueue::prune(uint64_t t)
{
    while (m_exitHead < m_exits.size() && m_exits[m_exitHead] <= t) ++m_exitHead;
    while (m_entryHead < m_entries.size() && m_entries[m_entryHead] <= t) ++m_entryHead;
    if (m_exitHead > 64 && m_exitHead * 2 > m_exits.size()) {
        m_exits.erase(m_exits.begin(), m_exits.begin() + long(m_exitHead));
        m_exitHead = 0;
    }
    if (m_entryHead > 64 && m_entryHead * 2 > m_entries.size()) {
        m_entries.erase(m_entries.begin(), m_entries.begin() + long(m_entryHead));
        m_entryHead = 0;
    }
    m_full.settle(t);
}

size_t ControllerQueue::occupancy(uint64_t t) const
{
    const auto ex = std::upper_bound(m_exits.begin() + long(m_exitHead), m_exits.end(), t);
    const auto en = std::upper_bound(m_entries.begin() + long(m_entryHead), m_entries.end(), t);
    return size_t(m_exits.end() - ex) - size_t(m_entries.end() - en);
}

} // namespace grug
