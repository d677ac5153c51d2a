// Checks of a run's inputs that do not stop it but must not stay silent: input rays
// that are not valid (counted by reason; they are traced as misses), a scene without
// triangles, and a scene outside the coordinate range the triangle test supports
// (Intersect.h; docs/ARCHITECTURE.md, "Scene limits"). Each finding is a warning,
// printed on stderr and listed in stats.json `warnings`.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "Intersect.h"
#include "geometry/Scene.h"

namespace grug {

// Input rays by the reason they are not valid (rayFault), for stats.json and the summary.
struct InvalidRays {
    std::array<uint64_t, kRayFaultCount> byFault{};

    void add(const Ray& r) { ++byFault[size_t(rayFault(r))]; }
    uint64_t total() const; // every invalid ray (all but RayFault::None)
    // {"nan": 3, "infinite": 0, "zero_direction": 1, "negative_tmin": 0, "tmin_above_tmax": 0}
    nlohmann::json json() const;
    // "3 nan, 1 zero_direction" (reasons with a count only); "" when there is none.
    std::string text() const;
    // The warning when any ray is invalid, or "".
    std::string warning(const std::string& source) const;
};

// Warnings about the scene as a whole: no triangles, or coordinates outside
// +-kMaxSceneCoordinate, or a bounding box whose largest side is below kMinSceneExtent.
std::vector<std::string> sceneWarnings(const Scene& scene, const std::string& sceneName);

} // namespace grug
