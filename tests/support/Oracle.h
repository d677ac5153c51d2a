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
OracleResult compareWithBruteForce(const Scene& s, const MemoryImage& img, Scheme scheme, const std::vector<Ray>& rays,
                                   Query q = Query::Closest);

// The GrUG oracle check of the hard and grid tests, as gtest expectations: closest and
// any-hit GrUG agree with brute force, at least 1 in 20 rays hits (the rays are not
// vacuous), and GrUG's closest hits equal the kd-tree's bit for bit. `what` names the
// case in the messages.
void expectGrugMatchesOracleAndKd(const Scene& s, const MemoryImage& img, const std::vector<Ray>& rays,
                                  const std::string& what);

} // namespace grug::test
