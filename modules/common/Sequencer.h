// The order of the approximately-timed model's decisions within one instant.
//
// Several SystemC processes can run at the same simulated time, and the kernel
// runs them in an order it does not promise (it follows its event heap, so any
// change to the set of events, even a no-op one, reorders them). A model whose
// decisions at time t depend on that order (which request an arbiter sees first,
// which core books the ALU first) gives results that change with unrelated
// edits. Here every AT decision (a core issuing, the interconnect arbitrating or
// responding, the DRAM controller admitting and advancing) is a callback run by
// one sequencer process:
//   - at time t it waits until no other activity is pending at t (deliveries
//     through payload event queues, zero-delay calls), so a decision at t sees
//     every input that arrives at t;
//   - then it runs the due decisions one at a time in a fixed order: by rank
//     (cores, arbiters, memories, responders), then by registration order;
//     after each, it lets the activity that decision caused settle first.
// A decision is requested for a time with at(); an earlier request stands.
// The result depends only on the model, not on the kernel's process order.
#pragma once

#include <cstdint>
#include <algorithm>
#include <functional>
#include <tuple>
#include <vector>

#include "Txn.h"

namespace grug {

class Sequencer : public sc_core::sc_module {
public:
    enum Rank : uint32_t { kCore = 0, kArbiter = 1, kMemory = 2, kResponder = 3 };
    using Decision = std::function<void()>;

    SC_HAS_PROCESS(Sequencer);
    explicit Sequencer(const sc_core::sc_module_name& name) : sc_core::sc_module(name)
    {
        SC_METHOD(run);
        sensitive << m_event;
        dont_initialize();
    }

    // The sequencer of this process's simulation (SystemC has one kernel per process).
    static Sequencer& get()
    {
        // Never destroyed: it must outlive every module, and the kernel ends with the process.
        static Sequencer* s = new Sequencer("sequencer");
        return *s;
    }

    uint32_t add(Rank rank, Decision d)
    {
        m_decisions.push_back({rank, std::move(d), kNever});
        return uint32_t(m_decisions.size() - 1);
    }

    // Run decision `id` at timePs (not before the current time). An earlier pending request stands.
    void at(uint32_t id, uint64_t timePs)
    {
        const uint64_t now = nowPs();
        if (timePs < now) timePs = now;
        Entry& e = m_decisions[id];
        if (e.due <= timePs) return;
        e.due = timePs; // a queued key with a later time is now stale, and skipped
        m_queue.push_back({timePs, e.rank, id});
        std::push_heap(m_queue.begin(), m_queue.end(), std::greater<>());
        arm(now);
    }
    void now(uint32_t id) { at(id, nowPs()); }

private:
    static constexpr uint64_t kNever = ~uint64_t(0);
    struct Entry {
        Rank rank;
        Decision fn;
        uint64_t due;
    };

    // Drops stale keys from the top: a decision's key is live while it equals its due time.
    void clean()
    {
        while (!m_queue.empty() && std::get<0>(m_queue.front()) != m_decisions[std::get<2>(m_queue.front())].due) pop();
    }
    void pop()
    {
        std::pop_heap(m_queue.begin(), m_queue.end(), std::greater<>());
        m_queue.pop_back();
    }
    void arm(uint64_t now)
    {
        clean();
        if (m_queue.empty()) return;
        const uint64_t t = std::get<0>(*m_queue.begin());
        // sc_event keeps the earliest of its pending notifications.
        if (t <= now)
            m_event.notify(sc_core::SC_ZERO_TIME);
        else
            m_event.notify(ps(t - now));
    }

    void run()
    {
        const uint64_t now = nowPs();
        if (sc_core::sc_pending_activity_at_current_time()) {
            m_event.notify(sc_core::SC_ZERO_TIME); // let the instant's other activity settle first
            return;
        }
        clean();
        if (!m_queue.empty() && std::get<0>(m_queue.front()) <= now) {
            const uint32_t id = std::get<2>(m_queue.front());
            pop();
            m_decisions[id].due = kNever;
            m_decisions[id].fn();
        }
        arm(now);
    }

    std::vector<Entry> m_decisions;
    // Min-heap of (due, rank, id); each decision has one live key (its due time).
    std::vector<std::tuple<uint64_t, uint32_t, uint32_t>> m_queue;
    sc_core::sc_event m_event;
};

} // namespace grug
