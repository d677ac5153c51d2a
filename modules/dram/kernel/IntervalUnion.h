// The total length of a union of intervals added in any order: how long at least
// one bank of a channel was open (active standby, for the DRAM energy). Intervals
// that can no longer meet a new one are folded into a running total by settle().
// No SystemC.
#pragma once

#include <algorithm>
#include <cstdint>
#include <iterator>
#include <map>

namespace grug {

class IntervalUnion {
public:
    // Adds [begin, end); empty intervals are ignored.
    void add(uint64_t begin, uint64_t end)
    {
        if (end <= begin) return;
        auto it = m_open.upper_bound(begin);
        if (it != m_open.begin() && std::prev(it)->second >= begin) {
            --it;
            begin = it->first;
            end = std::max(end, it->second);
            it = m_open.erase(it);
        }
        while (it != m_open.end() && it->first <= end) {
            end = std::max(end, it->second);
            it = m_open.erase(it);
        }
        m_open.emplace(begin, end);
    }
    // No interval added later will start before t: fold those that end by t.
    void settle(uint64_t t)
    {
        while (!m_open.empty() && m_open.begin()->second <= t) {
            m_settled += m_open.begin()->second - m_open.begin()->first;
            m_open.erase(m_open.begin());
        }
    }
    // The union's length within [0, until).
    uint64_t length(uint64_t until) const
    {
        uint64_t n = m_settled;
        for (const auto& [b, e] : m_open)
            if (b < until) n += std::min(e, until) - b;
        return n;
    }

private:
    std::map<uint64_t, uint64_t> m_open; // disjoint, not touching
    uint64_t m_settled = 0;
};

} // namespace grug
