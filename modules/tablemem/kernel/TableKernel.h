// The table memory's rules as data (no SystemC). Organisations:
//   sram: on-chip, `banks` banks each accepting one access per cycle, at most
//         `ports` accesses starting per cycle, fixed latency. Rules (picoseconds):
//         an access starts on a clock edge (clockEdgePs) at or after its arrival,
//         in bank (addr / kHashEntryBytes) % banks (bankOf), when both that bank
//         and a port are free for one period; its data is ready latencyCycles
//         periods after it starts (readyPs).
//   dram: the table is resident in DRAM; lookups go through the interconnect (the
//         wrapper forwards them) and only their waits are counted here (dramLookup).
// AT calls reserve() in arrival order: each bank and port is busy until its last
// access (exact FCFS); an access takes the port that freed last among those free
// when its bank is (best fit), so one waiting for its bank leaves an idle port to
// a later access of another bank. LT calls ltReserve() in any order (GrUG units run up to a
// quantum apart): banks and ports are gap-filling calendars. Waits are recorded per
// requesting unit. Bank conflicts: AT counts an access whose bank was busy at its
// clock edge; LT one that could not start at its clock edge (bank or port).
#pragma once

#include <cstdint>
#include <vector>

#include "Calendar.h"
#include "Clock.h"
#include "ConfigSchema.h"
#include "TableMemoryReport.h"
#include "WaitStats.h"

namespace grug {

struct TableMemoryConfig {
    bool inDram = false;
    uint64_t periodPs = 1000;
    uint32_t banks = 8;
    uint32_t ports = 2;
    uint32_t latencyCycles = 2;
    uint64_t windowPs = 1000000;

    // [table_memory] (ConfigSchema.h); the period and the window come from [core] and [stats].
    template <class V> void describe(V& v)
    {
        v.choice("organisation", inDram, Choices<bool>{{"sram", false}, {"dram", true}},
                 "Where the GrUG hash table lives: on-chip banked SRAM, or in DRAM.");
        v.pow2("banks", banks, 1, 256, "SRAM banks (table entries interleaved across banks).");
        v.count("ports", ports, 1, 64,
                "Read ports of the SRAM table, shared by its banks: an access takes its bank and any "
                "free port for one cycle.");
        v.count("latency_cycles", latencyCycles, 0, kMaxConfigCycles, "SRAM access latency in core cycles.");
    }
};

class TableKernel {
public:
    TableKernel(const TableMemoryConfig& cfg, uint32_t units);
    const TableMemoryConfig& config() const { return m_cfg; }

    // --- the rules ---
    uint64_t clockEdgePs(uint64_t tPs) const { return clockEdgeAtOrAfter(tPs, m_cfg.periodPs); }
    uint32_t bankOf(uint64_t addr) const;
    uint64_t readyPs(uint64_t startPs) const { return startPs + uint64_t(m_cfg.latencyCycles) * m_cfg.periodPs; }

    // --- sram ---
    // AT: the access of `unit` to addr arriving at arrivePs (calls in arrival order);
    // returns when its data is ready.
    uint64_t reserve(uint64_t arrivePs, uint64_t addr, uint32_t unit);
    // LT: the same in any call order; nowPs is the kernel's time (nothing is booked before it).
    uint64_t ltReserve(uint64_t arrivePs, uint64_t addr, uint32_t unit, uint64_t nowPs);

    // --- dram: a lookup of `unit` answered waitPs after it reached the table memory ---
    void dramLookup(uint32_t unit, uint64_t waitPs);

    // --- counters ---
    uint64_t accesses() const { return m_accesses; }
    uint64_t bankConflicts() const { return m_bankConflicts; }
    const std::vector<uint64_t>& accessesPerBank() const { return m_perBank; }
    const WaitStats& wait() const { return m_wait; }
    const WaitStats& waitOfUnit(uint32_t unit) const { return m_waitPerUnit.at(unit); }
    TableMemoryReport report() const; // stats.json timed.table_memory

private:
    // The earliest start >= t (a clock edge) with the bank and a port free for one period.
    uint64_t ltEarliest(const Calendar& bank, uint64_t t, size_t& port) const;
    // Counts an access in `bank` that starts at startPs; returns when its data is ready.
    uint64_t start(uint32_t bank, uint32_t unit, uint64_t arrivePs, uint64_t startPs, bool conflict);

    TableMemoryConfig m_cfg;
    std::vector<uint64_t> m_bankFreePs, m_portFreePs; // AT: busy until
    std::vector<Calendar> m_bankCal, m_portCal;       // LT bookings
    std::vector<WaitStats> m_waitPerUnit;
    WaitStats m_wait;
    uint64_t m_accesses = 0, m_bankConflicts = 0;
    std::vector<uint64_t> m_perBank;
};

} // namespace grug
