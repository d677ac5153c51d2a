// The total length of a union of intervals added in any order: how long at least
// one bank of a channel was open (active standby, for the DRAM energy). Intervals
// that can no longer meet a new one are folded into a running total by settle().
// No SystemC.
#pragma once

#include <algorithm>
#include <cstdint>
#include <iterator>
#include <vector>

namespace grug {

class IntervalUnion {
public:
    // Adds [begin, end); empty intervals are ignored.
    void add(uint64_t begin, uint64_t end)
    {
        if (end <= begin) return;
        // First open interval that starts after begin; merge with the one before it
        // if that reaches begin, and with every later one that starts by end.
        auto it = std::upper_bound(m_open.begin(), m_open.end(), begin,
                                   [](uint64_t v, const Interval& i) { return v < i.begin; });
        if (it != m_open.begin() && std::prev(it)->end >= begin) --it;
        auto last = it;
        while (last != m_open.end() && last->begin <= end) ++last;
        if (it == last) {
            m_open.insert(it, {begin, end});
            return;
        }
        it->begin = std::min(it->begin, begin);
        it->end = std::max(end, std::prev(last)->end);
        m_open.erase(it + 1, last);
    }
    // No interval added later will start before t: fold those that end by t.
    void settle(uint64_t t)
    {
        size_t n = 0;
        while (n < m_open.size() && m_open[n].end <= t) m_settled += m_open[n].end - m_open[n].begin, ++n;
        if (n) m_open.erase(m_open.begin(), m_open.begin() + long(n));
    }
    // The end of the interval that holds t (begin <= t < end), or t when none does.
    uint64_t endAt(uint64_t t) const
    {
        auto it = std::upper_bound(m_open.begin(), m_open.end(), t,
                                   [](uint64_t v, const Interval& i) { return v < i.begin; });
        if (it == m_open.begin()) return t;
        --it;
        return it->end > t ? it->end : t;
    }
    // The union's length within [0, until).
    uint64_t length(uint64_t until) const
    {
        uint64_t n = m_settled;
        for (const Interval& i : m_open)
            if (i.begin < until) n += std::min(i.end, until) - i.begin;
        return n;
    }

private:
    struct Interval {
        uint64_t begin, end;
    };
    std::vector<Interval> m_open; // disjoint, not touching, sorted
    uint64_t m_settled = 0;
};

} // namespace grug
