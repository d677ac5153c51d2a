// Runs a scheme over rays in the functional mode and compares with brute force.
#pragma once

#include <string>
#include <vector>

#include "FunctionalRun.h"
#include "geometry/Scene.h"
#include "image/MemoryImage.h"

namespace grug::test {

struct OracleResult {
    size_t rays = 0;
    size_t mismatches = 0;
    size_t hits = 0;
    std::string firstMismatch; // a readable description of the first disagreement
};

// Closest-hit: prim and t must be identical. Any-hit: hit/miss must agree, and a
// reported hit must be a real hit of that ray.
OracleResult compareWithBruteForce(const Scene& s, const MemoryImage& img, Scheme scheme,
                                   const std::vector<Ray>& rays, Query q = Query::Closest);

} // namespace grug::test
