// Busy intervals of a resource that serves one thing at a time, booked in any
// call order. The loosely-timed mode needs this: cores run up to a quantum apart,
// so a request with an earlier time can be booked after a later one; a plain
// "busy until" would queue it behind the later one and invent contention. Here it
// fills the gap before it instead. Intervals that end before `prune`'s time are
// forgotten, so the calendar stays small (about a quantum's worth of bookings).
#pragma once

#include <cstdint>
#include <iterator>
#include <map>

namespace grug {

class Calendar {
public:
    // The earliest start >= t at which [start, start + duration) is free.
    uint64_t earliest(uint64_t t, uint64_t duration) const
    {
        auto it = m_busy.upper_bound(t);
        if (it != m_busy.begin()) {
            auto prev = std::prev(it);
            if (prev->second > t) t = prev->second;
        }
        while (it != m_busy.end() && it->first < t + duration) {
            if (it->second > t) t = it->second;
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
        // Insert [t, t + duration) and merge with touching neighbours.
        uint64_t start = t, end = t + duration;
        auto next = m_busy.lower_bound(start);
        if (next != m_busy.begin()) {
            auto prev = std::prev(next);
            if (prev->second == start) {
                start = prev->first;
                m_busy.erase(prev);
            }
        }
        next = m_busy.find(end);
        if (next != m_busy.end()) {
            end = next->second;
            m_busy.erase(next);
        }
        m_busy[start] = end;
    }
    // Forgets intervals that end at or before t (nothing can be booked before t any more).
    void prune(uint64_t t)
    {
        while (!m_busy.empty() && m_busy.begin()->second <= t) m_busy.erase(m_busy.begin());
    }
    size_t intervals() const { return m_busy.size(); }

private:
    std::map<uint64_t, uint64_t> m_busy; // start -> end, disjoint
};

} // namespace grug
