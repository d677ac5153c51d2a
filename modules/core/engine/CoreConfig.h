// [core]: a core's own timing, declared once with its keys (ConfigSchema.h).
// How many cores and their clock are the platform's (CoreParams, Params.h).
#pragma once

#include <cstdint>

#include "ConfigSchema.h"

namespace grug {

struct CoreConfig {
    uint32_t raysInFlight = 8;
    uint32_t cyclesNode = 2, cyclesLeaf = 1, cyclesTriangle = 12, cyclesPush = 1, cyclesPop = 1;
    uint32_t cyclesRaySetup = 4;

    template <class V> void describe(V& v)
    {
        v.count("rays_in_flight", raysInFlight, 1, 4096, "Rays each core keeps in flight to hide memory latency.");
        v.count("cycles_node", cyclesNode, 0, kMaxConfigCycles,
                "Cycles to decode one interior kd node and pick children.");
        v.count("cycles_leaf", cyclesLeaf, 0, kMaxConfigCycles,
                "Cycles to start a leaf (read its triangle list header).");
        v.count("cycles_triangle", cyclesTriangle, 0, kMaxConfigCycles, "Cycles of one watertight ray/triangle test.");
        v.count("cycles_push", cyclesPush, 0, kMaxConfigCycles, "Cycles of one traversal-stack push.");
        v.count("cycles_pop", cyclesPop, 0, kMaxConfigCycles, "Cycles of one traversal-stack pop.");
        v.count("cycles_ray_setup", cyclesRaySetup, 0, kMaxConfigCycles,
                "Cycles to set up a ray (reciprocal direction, clip to the scene box).");
    }
};

} // namespace grug
