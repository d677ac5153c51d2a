#include "InputChecks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace grug {

uint64_t InvalidRays::total() const
{
    uint64_t n = 0;
    for (size_t f = 1; f < byFault.size(); ++f) n += byFault[f];
    return n;
}

nlohmann::json InvalidRays::json() const
{
    nlohmann::json j = nlohmann::json::object();
    for (size_t f = 1; f < byFault.size(); ++f) j[rayFaultName(RayFault(f))] = byFault[f];
    return j;
}

std::string InvalidRays::text() const
{
    std::string s;
    for (size_t f = 1; f < byFault.size(); ++f)
        if (byFault[f]) s += (s.empty() ? "" : ", ") + std::to_string(byFault[f]) + " " + rayFaultName(RayFault(f));
    return s;
}

std::string InvalidRays::warning(const std::string& source) const
{
    const uint64_t n = total();
    if (n == 0) return "";
    return std::to_string(n) + (n == 1 ? " input ray" : " input rays") + " of " + source + " " +
           (n == 1 ? "is" : "are") + " not valid and traced as misses: " + text() +
           " (a valid ray has a finite origin, a finite non-zero direction and 0 <= tmin <= tmax)";
}

namespace {

std::string num(double v)
{
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", v);
    return b;
}

} // namespace

std::vector<std::string> sceneWarnings(const Scene& scene, const std::string& sceneName)
{
    std::vector<std::string> w;
    if (scene.triangles.empty()) {
        w.push_back("scene " + sceneName + " has no triangles: every ray misses");
        return w;
    }
    const Aabb b = scene.bounds();
    float far = 0.0f, extent = 0.0f;
    for (int a = 0; a < 3; ++a) {
        far = std::max({far, std::abs(b.lo[a]), std::abs(b.hi[a])});
        extent = std::max(extent, b.hi[a] - b.lo[a]); // inf when the box spans more than FLT_MAX
    }
    const std::string range = "the supported range is |coordinate| <= 2^39 (" + num(kMaxSceneCoordinate) +
                              ") and a bounding box of at least 2^-30 (" + num(kMinSceneExtent) +
                              ") along its longest side (docs/ARCHITECTURE.md, Scene limits); scale the scene "
                              "into it, or hits may be lost or wrong";
    if (far > kMaxSceneCoordinate)
        w.push_back("scene " + sceneName + " has coordinates up to " + num(far) + ": " + range);
    if (extent < kMinSceneExtent)
        w.push_back("scene " + sceneName + " spans only " + num(extent) + " along its longest side: " + range);
    return w;
}

} // namespace grug
