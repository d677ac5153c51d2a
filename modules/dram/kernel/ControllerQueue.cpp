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

namespace {

// Inserts v into the sorted vec[head, end) after every element <= v (upper_bound's
// place). Bookings are mostly the latest so far: look at the last few first.
void insertSorted(std::vector<uint64_t>& vec, size_t head, uint64_t v)
{
    size_t i = vec.size();
    const size_t stop = i - head > 8 ? i - 8 : head;
    while (i > stop && vec[i - 1] > v) --i;
    if (i == stop && i > head && vec[i - 1] > v)
        i = size_t(std::upper_bound(vec.begin() + long(head), vec.begin() + long(stop), v) - vec.begin());
    vec.insert(vec.begin() + long(i), v);
}

} // namespace

void ControllerQueue::add(uint64_t entry, uint64_t exit)
{
    GRUG_CHECK(entry <= exit, "DRAM queue entry at " << entry << " after its exit at " << exit);
    insertSorted(m_exits, m_exitHead, exit);
    insertSorted(m_entries, m_entryHead, entry);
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
