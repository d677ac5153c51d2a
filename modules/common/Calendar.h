// Busy intervals of a resource that serves one thing at a time, booked in any
// call order. The loosely-timed mode needs this: cores run up to a quantum apart,
// so a request with an earlier time can be booked after a later one; a plain
// "busy until" would queue it behind the later one and invent contention. Here it
// fills the gap before it instead. Intervals that end before `prune`'s time are
// forgotten, so the calendar stays small (about a quantum's worth of bookings).
#pragma once

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace grug {

// Intervals live in a sorted vector (bookings mostly land at or near its end, and
// prune() drops a prefix), which costs no allocation per booking; an insert moves
// whichever side of it is shorter, into the pruned prefix's slack when there is some.
class Calendar {
public:
    // Every booking lasts at least minDuration (a clock period, a fixed slot): a gap
    // shorter than that can never hold one, so it is merged into its neighbours as
    // if booked. That changes no answer and keeps the calendar short, since bookings
    // at times off this resource's clock grid leave such slivers between them.
    explicit Calendar(uint64_t minDuration = 1) : m_min(minDuration < 1 ? 1 : minDuration) {}

    // The earliest start >= t at which [start, start + duration) is free.
    uint64_t earliest(uint64_t t, uint64_t duration) const
    {
        checkDuration(duration);
        size_t at;
        return scan(t, duration, at);
    }
    // Books [start, start + duration) at the earliest start >= t; returns start.
    // One search: the scan of earliest() ends where the booking goes.
    uint64_t reserve(uint64_t t, uint64_t duration)
    {
        if (duration == 0) return t;
        checkDuration(duration);
        size_t at;
        t = scan(t, duration, at);
        place(at, t, t + duration);
        return t;
    }
    // Books an interval known to be free (from earliest()).
    void book(uint64_t t, uint64_t duration)
    {
        if (duration == 0) return;
        checkDuration(duration);
        // First interval starting at or after t.
        const auto next = std::lower_bound(m_busy.begin() + long(m_head), m_busy.end(), t,
                                           [](const Interval& i, uint64_t v) { return i.start < v; });
        place(size_t(next - m_busy.begin()), t, t + duration);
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
    // The earliest start >= t free for `duration`, and where a booking there goes: every
    // interval before m_busy[at] ends by the start, m_busy[at] starts after its end.
    uint64_t scan(uint64_t t, uint64_t duration, size_t& at) const
    {
        // First interval that ends after t (ends are sorted, as the intervals are disjoint).
        at = size_t(std::upper_bound(m_busy.begin() + long(m_head), m_busy.end(), t,
                                     [](uint64_t v, const Interval& i) { return v < i.end; }) -
                    m_busy.begin());
        for (; at < m_busy.size() && m_busy[at].start < t + duration; ++at)
            if (m_busy[at].end > t) t = m_busy[at].end;
        return t;
    }
    void checkDuration(uint64_t duration) const
    {
        if (duration != 0 && duration < m_min) tooShort(duration, m_min);
    }
    [[noreturn]] __attribute__((noinline, cold)) static void tooShort(uint64_t duration, uint64_t minimum)
    {
        throw std::logic_error("calendar booking of " + std::to_string(duration) +
                               " ps, shorter than its declared minimum of " + std::to_string(minimum));
    }
    // Adds the free [t, end) before m_busy[at] (the first interval starting at or after
    // end), merged with the neighbours it touches or leaves a gap shorter than m_min
    // to. An insert or an erase moves the shorter side: the tail, or the live prefix
    // into the pruned slack before it.
    void place(size_t at, uint64_t t, uint64_t end)
    {
        const bool joinPrev = at > m_head && t - m_busy[at - 1].end < m_min;
        const bool joinNext = at < m_busy.size() && m_busy[at].start - end < m_min;
        if (joinPrev && joinNext) {
            m_busy[at - 1].end = m_busy[at].end;
            if (at - m_head < m_busy.size() - at) { // drop m_busy[at]: shift the prefix right
                std::move_backward(m_busy.begin() + long(m_head), m_busy.begin() + long(at),
                                   m_busy.begin() + long(at) + 1);
                ++m_head;
            } else {
                m_busy.erase(m_busy.begin() + long(at));
            }
        } else if (joinPrev) {
            m_busy[at - 1].end = end;
        } else if (joinNext) {
            m_busy[at].start = t;
        } else if (m_head > 0 && at - m_head < m_busy.size() - at) { // shift the prefix left
            std::move(m_busy.begin() + long(m_head), m_busy.begin() + long(at), m_busy.begin() + long(m_head) - 1);
            --m_head;
            m_busy[at - 1] = {t, end};
        } else {
            m_busy.insert(m_busy.begin() + long(at), {t, end});
        }
    }

    // [start, end), disjoint, sorted. A plain struct, so inserting moves the tail
    // with one memmove (std::pair's assignment is not trivial: element by element).
    struct Interval {
        uint64_t start, end;
    };
    uint64_t m_min;
    std::vector<Interval> m_busy;
    size_t m_head = 0; // m_busy[0, m_head) are pruned
};

} // namespace grug
