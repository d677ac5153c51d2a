// stats.json schemes.grug.timed.table_memory, filled by TableKernel::report.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "StatsFields.h"
#include "WaitStats.h"

namespace grug {

struct TableMemoryReport {
    std::string organisation; // "sram" or "dram"
    uint64_t accesses = 0, bankConflicts = 0;
    std::vector<uint64_t> accessesPerBank;
    WaitReport wait;
    std::vector<WaitReport> waitPerUnit;
    template <class V> void fields(V& v)
    {
        v("organisation", organisation);
        v("accesses", accesses);
        v("bank_conflicts", bankConflicts);
        v("accesses_per_bank", accessesPerBank);
        v("wait", wait);
        v("wait_per_unit", waitPerUnit);
    }
};

} // namespace grug
