// The controller queue of one channel of the loosely-timed DRAM (DramReservation),
// bounded as the banked model's queueDepth bounds AT's: a booked request is in it
// from its entry to its exit (its last burst's RD), and one that finds it full
// enters at the first exit after which it has room, counting every booked request,
// those held back to enter later included. So requests held back together enter
// one exit each, in turn, as from AT's FIFO backlog. Bookings come in any time
// order (cores run up to a quantum apart). No SystemC.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "IntervalUnion.h"

namespace grug {

class ControllerQueue {
public:
    explicit ControllerQueue(uint32_t depth = 1) : m_depth(depth < 1 ? 1 : depth) {}

    // The first time >= t at which the queue holds fewer than `depth` requests: t,
    // or an exit after it (between exits the queue only fills).
    uint64_t admission(uint64_t t)
    {
        return m_exits.size() - m_exitHead < m_depth ? t : scan(t); // fewer booked than depth: never full
    }
    // A request that enters at `entry` and leaves at `exit` (entry <= exit).
    void add(uint64_t entry, uint64_t exit);
    // Nothing will be asked about or added before t any more: forget what ends by t.
    void prune(uint64_t t);
    // Requests with entry <= t < exit.
    size_t occupancy(uint64_t t) const;

private:
    uint64_t scan(uint64_t t);
    uint32_t m_depth;
    // The requests twice, sorted: their exits and their entries. At t the queue
    // holds #(exit > t) - #(entry > t) of them (entry <= exit): two binary searches.
    // Both lists drop a prefix that ends (exits) or starts (entries) by the prune
    // time, which no later t can precede.
    std::vector<uint64_t> m_exits, m_entries;
    size_t m_exitHead = 0, m_entryHead = 0;
    // Times the queue is known to be full at: each admission that found it full from
    // its t up to its answer adds [t, answer). Bookings only add to the queue, so
    // such a time stays full, and a later admission jumps over it (a hot channel
    // holds a long line back, which each request would walk again).
    IntervalUnion m_full;
};

} // namespace grug
