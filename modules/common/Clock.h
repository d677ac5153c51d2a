// Time on a clock grid, in integer picoseconds. No SystemC.
#pragma once

#include <cstdint>

namespace grug {

// The first edge of a clock of period periodPs (> 0) at or after t.
inline uint64_t clockEdgeAtOrAfter(uint64_t t, uint64_t periodPs)
{
    return (t + periodPs - 1) / periodPs * periodPs;
}

} // namespace grug
