// Triangle-box clipping for the kd builder's "perfect splits": the bounds of the
// part of a triangle that lies inside a closed box, computed in double.
#pragma once

#include <glm/glm.hpp>

#include "geometry/Aabb.h"

namespace grug {

// Relative tolerance of clipTriangleBounds: a triangle that misses the box by at most
// kClipTolerance * (largest |coordinate| of the triangle and the finite box corners)
// counts as touching it. The tolerance makes the result conservative despite rounding and
// makes "touching" decisions agree between a box and its sub-boxes (a smaller box never
// has a larger tolerance), which is what keeps the kd builder from losing triangles.
constexpr double kClipTolerance = 1e-12;

// Bounds of (triangle ∩ closed box) by Sutherland–Hodgman clipping of the triangle
// polygon against the 6 planes. Returns an empty AabbD when they do not intersect.
// Conservative: the result contains every point of triangle ∩ box, and it always lies
// inside the box (it is clamped). A triangle entirely inside the box returns its exact
// bounds. Degenerate triangles (collinear or a single point) clip as segments / points.
AabbD clipTriangleBounds(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, const AabbD& box);

} // namespace grug
