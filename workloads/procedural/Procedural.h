// Deterministic procedural scenes: a lit room, a heightfield terrain and a forest of
// instanced trees, each grown to a requested triangle count. They let every run work
// without shared scene files, and give sweeps a knob (triangle count) the .glb scenes lack.
// Output depends only on (kind, count, seed): the generators use their own integer PRNG
// and noise, never std:: distributions, so every platform builds the same scene.
#pragma once

#include <cstdint>
#include <string>

#include "geometry/Scene.h"

namespace grug {

// The default scene must stay small: a 256x256 run on it is the quick smoke test.
constexpr uint64_t kDefaultTriangles = 20000;
constexpr uint64_t kDefaultSeed = 1;
// Upper bound for a requested count: keeps a typo from asking for terabytes.
constexpr uint64_t kMaxProceduralTriangles = 50000000;

// Closed box room (floor, ceiling, 4 walls) with a point light near the ceiling, an
// emissive ceiling panel, a mirror sphere, a glass sphere and a displaced torus knot whose
// tessellation takes up the rest of the budget; a camera inside the room looking in.
Scene makeRoom(uint64_t targetTriangles, uint64_t seed);
// fBm heightfield grid sized to the target, a directional sun and a camera; diffuse only.
Scene makeTerrain(uint64_t targetTriangles, uint64_t seed);
// Ground plane plus N copies of a ~300-triangle tree at seeded positions, rotations and
// scales. No lights, so a run on it pays nothing for shadows.
Scene makeForest(uint64_t targetTriangles, uint64_t seed);
// makeRoom(kDefaultTriangles, kDefaultSeed): what the main job runs with no scene argument.
Scene makeDefaultScene();

// Scene specs: "proc:<kind>[:<triangles>[:<seed>]]", kind in room|terrain|forest|default,
// e.g. "proc:terrain:100000:7". Count defaults to kDefaultTriangles, seed to kDefaultSeed;
// "proc:default" takes neither.
bool isProceduralSpec(const std::string& spec); // starts with "proc:"
// Throws InputError naming the spec and the offending part when the spec is malformed.
Scene makeProcedural(const std::string& spec);

} // namespace grug
