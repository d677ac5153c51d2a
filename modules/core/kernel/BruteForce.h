// The correctness oracle: every triangle, the same watertight test, the same
// tie-break. Reads the scene directly (it is an oracle, not a model).
#pragma once

#include "geometry/Ray.h"
#include "geometry/Scene.h"

namespace grug {

Hit bruteForce(const Scene& scene, const Ray& ray, Query q = Query::Closest);

} // namespace grug
