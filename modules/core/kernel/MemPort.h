// What a traversal step machine says to the outside world: the next memory
// request, and how much compute it did since the last one. The functional driver
// answers requests at once from the memory image; the timed modules decide when.
#pragma once

#include <cstdint>

#include "image/Layout.h"

namespace grug {

struct MemRequest {
    uint64_t addr = 0;
    uint32_t bytes = 0;
    Region region = Region::KdNodes;
};

// Work done by a kernel between two memory requests (for the timed modes'
// per-operation cycle costs) and in total (for the functional counts).
struct OpCounts {
    uint64_t nodeVisits = 0; // kd or GrUG subtree nodes decoded
    uint64_t leafVisits = 0;
    uint64_t triTests = 0;
    uint64_t pushes = 0;
    uint64_t pops = 0;
    // GrUG unit work (zero for the kd baseline).
    uint64_t hashLookups = 0;
    uint64_t groupsVisited = 0;
    uint64_t ddaSteps = 0;

    OpCounts& operator+=(const OpCounts& o)
    {
        hashLookups += o.hashLookups;
        groupsVisited += o.groupsVisited;
        ddaSteps += o.ddaSteps;
        nodeVisits += o.nodeVisits;
        leafVisits += o.leafVisits;
        triTests += o.triTests;
        pushes += o.pushes;
        pops += o.pops;
        return *this;
    }
};

} // namespace grug
