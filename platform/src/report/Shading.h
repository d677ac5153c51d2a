// Simple shading from the ray tree, for the frame's colour, depth, id and normal
// layers: a primary hit takes its material colour, lit by its shadow rays (the
// unoccluded fraction) or, without shadow rays, by a headlight; AO darkens it; mirror
// and glass surfaces mix in the colour their reflection/refraction ray found.
#pragma once

#include <cstdint>
#include <vector>

#include "ImageOutput.h"
#include "geometry/Scene.h"
#include "rays/RayJobs.h"

namespace grug {

// Shades whole ray trees: jobs[0..primaries) are the primary rays of pixels firstPixel,
// firstPixel + 1, ... and the other jobs their descendants (children after parents).
// `f` must already have its layers for the whole frame (FrameLayers::resize).
void shadeRays(FrameLayers& f, const Scene& scene, const std::vector<RayJob>& jobs, const std::vector<Hit>& hits,
               uint64_t firstPixel, size_t primaries);

} // namespace grug
