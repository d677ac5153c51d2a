// Small scenes built in code for tests.
#pragma once

#include <cstdint>

#include "geometry/Scene.h"

namespace grug::test {

// n random triangles of random size in the unit cube (seeded).
Scene randomSoup(size_t n, uint64_t seed, float maxEdge = 0.2f);
// An nx x ny grid of axis-aligned unit quads in z = 0 (two triangles each): every
// edge lies on a potential split plane.
Scene quadGrid(int nx, int ny);
// Appends triangle (a, b, c) with material 0.
void addTriangle(Scene& s, glm::vec3 a, glm::vec3 b, glm::vec3 c);
// A scene with one default material and no triangles.
Scene emptyScene(const char* name);

} // namespace grug::test
