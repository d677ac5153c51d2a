// [grug_unit]: the GrUG unit's timing (hash, DDA, done buffer), declared once with
// its keys (ConfigSchema.h). The unit runs on its core's clock.
#pragma once

#include <cstdint>

#include "ConfigSchema.h"

namespace grug {

struct GrugUnitConfig {
    uint32_t hashInitCycles = 2, hashCycles = 1, ddaInitCycles = 4;
    // false: the DDA steps cell by cell, ddaStepsPerCycle per cycle; true: it computes
    // a group's exit in closed form in ddaGroupCycles, whatever the cells crossed.
    bool ddaGroup = false;
    uint32_t ddaStepsPerCycle = 1, ddaGroupCycles = 8;
    uint32_t doneBufferCapacity = 16, doneCycles = 1, rehashCycles = 1;

    template <class V> void describe(V& v)
    {
        v.count("hash_init_cycles", hashInitCycles, 0, kMaxConfigCycles,
                "Cycles to quantise a ray origin and form its first cell hash.");
        v.count("hash_cycles", hashCycles, 0, kMaxConfigCycles, "Cycles to issue one hash-table lookup.");
        v.count("dda_init_cycles", ddaInitCycles, 0, kMaxConfigCycles, "Cycles to set up the integer DDA for a ray.");
        v.choice("dda", ddaGroup, Choices<bool>{{"cell", false}, {"group", true}},
                 "How the DDA finds a group's exit: cell = one cell step at a time (dda_steps_per_cycle), "
                 "group = in closed form, dda_group_cycles per group crossed (docs/GRUG.md).");
        v.count("dda_steps_per_cycle", ddaStepsPerCycle, 1, 8,
                "DDA cell steps the unit performs per cycle (grug_unit.dda = \"cell\").");
        v.count("dda_group_cycles", ddaGroupCycles, 0, kMaxConfigCycles,
                "Cycles the DDA is busy per group crossed with grug_unit.dda = \"group\": three "
                "products, a minimum and two divisions (docs/GRUG.md).");
        v.count("done_buffer_capacity", doneBufferCapacity, 1, 4096,
                "Entries of the done buffer, one per GrUG ray in the unit from its first hash to its retirement: "
                "a core traces at most min(core.rays_in_flight, this) GrUG rays at once.");
        v.count("done_cycles", doneCycles, 0, kMaxConfigCycles, "Cycles to check and update the done buffer.");
        v.count("rehash_cycles", rehashCycles, 0, kMaxConfigCycles, "Cycles to re-hash at a group exit point.");
    }
};

} // namespace grug
