// Busy intervals of a resource that serves one thing at a time, booked in any
// call order. The loosely-timed mode needs this: cores run up to a quantum apart,
// so a request with an earlier time can be booked after a later one; a plain
// "busy until" would queue it behind the later one and invent contention. Here it
// fills the gap before it instead. Intervals that end before `prune`'s time are
// forgotten, so the calendar stays small (about a quantum's worth of bookings).
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

namespace grug {

// Intervals live in a sorted vector (bookings mostly land at or near its end, and
// prune() drops a prefix), which costs no allocation per booking.
class Calendar {
public:
    // The earliest start >= t at which [start, start + duration) is free.
    uint64_t earliest(uint64_t t, uint64_t duration) const
    {
        // First interval that ends after t (ends are sorted, as the intervals are disjoint).
        auto it = std::upper_bound(m_busy.begin() + long(m_head), m_busy.end(), t,
                                   [](uint64_t v, const Interval& i) { return v < i.end; });
        while (it != m_busy.end() && it->start < t + duration) {
            if (it->end > t) t = it->end;
            ++it;
        }
        return t;
    }
    // Books [start, start + duration) at the earliest start >= t; returns start.
    uint64_t reserve(uint64_t t, uint64_t duration)
    {
        if (duration == 0) return t;
        t = earliest(t, duration);
        book(t, duration);
        return t;
    }
    // Books an interval known to be free (from earliest()).
    void book(uint64_t t, uint64_t duration)
    {
        if (duration == 0) return;
        const uint64_t end = t + duration;
        // First interval starting at or after t; merge with touching neighbours.
        auto next = std::lower_bound(m_busy.begin() + long(m_head), m_busy.end(), t,
                                     [](const Interval& i, uint64_t v) { return i.start < v; });
        const bool joinPrev = next != m_busy.begin() + long(m_head) && std::prev(next)->end == t;
        const bool joinNext = next != m_busy.end() && next->start == end;
        if (joinPrev && joinNext) {
            std::prev(next)->end = next->end;
            m_busy.erase(next);
        } else if (joinPrev) {
            std::prev(next)->end = end;
        } else if (joinNext) {
            next->start = t;
        } else {
            m_busy.insert(next, {t, end});
        }
    }
    // Forgets intervals that end at or before t (nothing can be booked before t any more).
    void prune(uint64_t t)
    {
        while (m_head < m_busy.size() && m_busy[m_head].end <= t) ++m_head;
        if (m_head > 64 && m_head * 2 > m_busy.size()) {
            m_busy.erase(m_busy.begin(), m_busy.begin() + long(m_head));
            m_head = 0;
        }
    }
    size_t intervals() const { return m_busy.size() - m_head; }
    // End of the last booking (0 when empty).
    uint64_t lastEnd() const { return intervals() ? m_busy.back().end : 0; }

private:
    // [start, end), disjoint, sorted. A plain struct, so inserting moves the tail
    // with one memmove (std::pair's assignment is not trivial: element by element).
    struct Interval {
        uint64_t start, end;
    };
    std::vector<Interval> m_busy;
    size_t m_head = 0; // m_busy[0, m_head) are pruned
};

} // namespace grug
