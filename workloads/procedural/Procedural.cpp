// Scene-spec parsing, the default scene and the lit room. Terrain and forest live in
// ProceduralOutdoor.cpp; the shared PRNG, noise and mesh builder in ProceduralKit.h.
#include "procedural/Procedural.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "geometry/Error.h"
#include "procedural/ProceduralKit.h"

namespace grug {

namespace proc {

void checkTarget(uint64_t targetTriangles, const char* who)
{
    if (targetTriangles == 0 || targetTriangles > kMaxProceduralTriangles)
        throw InputError(std::string(who) + ": target triangle count " + std::to_string(targetTriangles) +
                         " is outside 1.." + std::to_string(kMaxProceduralTriangles));
}

} // namespace proc

namespace {

using namespace proc;

// Room box: x and z in [-kRoomHalf, kRoomHalf], y in [0, kRoomHeight].
constexpr float kRoomHalf = 4.0f;
constexpr float kRoomHeight = 5.0f;
constexpr uint64_t kRoomFixedTriangles = 14; // 6 faces + emissive panel, 2 triangles each
constexpr uint64_t kMinSphereTriangles = 24; // 3 stacks: the coarsest UV sphere
constexpr uint64_t kMinKnotTriangles = 36;   // 6 x 3 tube quads
// Tube length / circumference of the knot: makes its quads roughly square.
constexpr double kKnotAspect = 7.0;

// Axis-aligned quad facing `normal` (the room's inside for walls).
void addFlatQuad(MeshBuilder& mb, glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, glm::vec3 normal, uint32_t mat)
{
    uint32_t ia = mb.vertex(a, normal), ib = mb.vertex(b, normal);
    uint32_t ic = mb.vertex(c, normal), id = mb.vertex(d, normal);
    mb.quad(ia, ib, ic, id, mat);
}

// Stacks of a UV sphere with 2*stacks slices: it has 4*stacks*(stacks-1) triangles.
uint32_t sphereStacks(uint64_t budget)
{
    double n = std::round((1.0 + std::sqrt(1.0 + double(budget))) / 2.0);
    return std::max<uint32_t>(3, uint32_t(n));
}

void addUvSphere(MeshBuilder& mb, glm::vec3 center, float radius, uint32_t stacks, uint32_t mat)
{
    const uint32_t slices = 2 * stacks;
    mb.reserve(2 + uint64_t(stacks - 1) * slices, 4ull * stacks * (stacks - 1));
    const glm::vec3 up(0.0f, 1.0f, 0.0f);
    uint32_t top = mb.vertex(center + radius * up, up);
    const uint32_t first = mb.vertexCount();
    for (uint32_t k = 1; k < stacks; ++k) {
        float phi = kPi * float(k) / float(stacks);
        for (uint32_t s = 0; s < slices; ++s) {
            float theta = 2.0f * kPi * float(s) / float(slices);
            glm::vec3 dir(std::sin(phi) * std::cos(theta), std::cos(phi), std::sin(phi) * std::sin(theta));
            mb.vertex(center + radius * dir, dir);
        }
    }
    uint32_t bottom = mb.vertex(center - radius * up, -up);
    auto ring = [&](uint32_t k, uint32_t s) { return first + (k - 1) * slices + s % slices; };
    for (uint32_t s = 0; s < slices; ++s) {
        mb.triangle(top, ring(1, s), ring(1, s + 1), mat);
        for (uint32_t k = 1; k + 1 < stacks; ++k)
            mb.quad(ring(k, s), ring(k, s + 1), ring(k + 1, s + 1), ring(k + 1, s), mat);
        mb.triangle(bottom, ring(stacks - 1, s), ring(stacks - 1, s + 1), mat);
    }
}

// A (2,3) torus knot tube with noise bumps, U x V quads, closed in both directions so
// the surface has no seam: 2*U*V triangles.
void addTorusKnot(MeshBuilder& mb, glm::vec3 center, float scale, uint64_t budget, uint64_t seed, uint32_t mat)
{
    const double rings = std::round(std::sqrt(double(budget) / (2.0 * kKnotAspect)));
    const auto V = std::max<uint32_t>(3, uint32_t(rings));
    const auto U = std::max<uint32_t>(6, uint32_t(std::round(double(budget) / (2.0 * V))));
    constexpr float p = 2.0f, q = 3.0f;
    constexpr float kTube = 0.55f;    // tube radius, knot units (curve radius is 1..3)
    constexpr float kBump = 0.12f;    // displacement amplitude, knot units
    constexpr float kBumpFreq = 2.5f; // noise frequency, per knot unit
    const uint64_t noiseSeed = mix64(seed ^ 0x6b6e6f74ull);

    mb.reserve(uint64_t(U) * V, 2ull * U * V);
    const uint32_t first = mb.vertexCount();
    for (uint32_t i = 0; i < U; ++i) {
        float t = 2.0f * kPi * float(i) / float(U);
        float r = 2.0f + std::cos(q * t);
        glm::vec3 P(r * std::cos(p * t), r * std::sin(p * t), -std::sin(q * t));
        float dr = -q * std::sin(q * t);
        glm::vec3 T(dr * std::cos(p * t) - r * p * std::sin(p * t), dr * std::sin(p * t) + r * p * std::cos(p * t),
                    -q * std::cos(q * t));
        // The position vector as reference keeps the frame periodic (no twist at the seam)
        // and is never parallel to T, since the knot always winds around the axis.
        glm::vec3 B = glm::normalize(glm::cross(T, P));
        glm::vec3 N = glm::normalize(glm::cross(B, T));
        for (uint32_t j = 0; j < V; ++j) {
            float a = 2.0f * kPi * float(j) / float(V);
            glm::vec3 dir = std::cos(a) * N + std::sin(a) * B;
            glm::vec3 base = P + kTube * dir;
            float bump = kBump * fbm3(noiseSeed, base * kBumpFreq, 4);
            mb.vertex(center + scale * (base + bump * dir), dir);
        }
    }
    const size_t triStart = mb.triangleCount();
    for (uint32_t i = 0; i < U; ++i) {
        uint32_t i1 = (i + 1) % U;
        for (uint32_t j = 0; j < V; ++j) {
            uint32_t j1 = (j + 1) % V;
            mb.quad(first + i * V + j, first + i1 * V + j, first + i1 * V + j1, first + i * V + j1, mat);
        }
    }
    mb.smoothNormals(first, triStart);
}

} // namespace

Scene makeRoom(uint64_t targetTriangles, uint64_t seed)
{
    checkTarget(targetTriangles, "makeRoom");
    Scene scene;
    scene.name = sceneName("room", targetTriangles, seed);
    MeshBuilder mb(scene);
    Rng rng(seed);

    const uint32_t matWall = mb.material(diffuse("wall", {0.75f, 0.75f, 0.72f}));
    const uint32_t matFloor = mb.material(diffuse("floor", {0.55f, 0.45f, 0.35f}));
    const uint32_t matLeft = mb.material(diffuse("wall_red", {0.65f, 0.12f, 0.1f}));
    const uint32_t matRight = mb.material(diffuse("wall_green", {0.15f, 0.5f, 0.15f}));
    Material panel = diffuse("ceiling_panel", {1.0f, 1.0f, 1.0f});
    panel.emissive = {1.0f, 0.95f, 0.85f};
    panel.emissiveStrength = 8.0f;
    const uint32_t matPanel = mb.material(panel);
    Material mirror = diffuse("mirror", {0.95f, 0.95f, 0.95f});
    mirror.metallic = 1.0f;
    mirror.roughness = 0.05f;
    const uint32_t matMirror = mb.material(mirror);
    Material glass = diffuse("glass", {1.0f, 1.0f, 1.0f});
    glass.transmission = 1.0f;
    glass.ior = 1.5f;
    glass.roughness = 0.0f;
    const uint32_t matGlass = mb.material(glass);
    Material knot = diffuse("knot", {rng.uniform(0.3f, 0.9f), rng.uniform(0.3f, 0.9f), rng.uniform(0.3f, 0.9f)});
    knot.roughness = 0.5f;
    const uint32_t matKnot = mb.material(knot);

    // Budget: the spheres get 8% each, the knot the rest (its count is adjustable to
    // within one tube ring, which is what keeps the total near the target).
    const uint32_t sphereN = sphereStacks(std::max<uint64_t>(kMinSphereTriangles, targetTriangles * 8 / 100));
    const uint64_t sphereTris = 4ull * sphereN * (sphereN - 1);
    const uint64_t used = kRoomFixedTriangles + 2 * sphereTris;
    const uint64_t knotBudget =
        std::max<uint64_t>(kMinKnotTriangles, targetTriangles > used ? targetTriangles - used : 0);

    const float h = kRoomHalf, H = kRoomHeight;
    addFlatQuad(mb, {-h, 0, -h}, {h, 0, -h}, {h, 0, h}, {-h, 0, h}, {0, 1, 0}, matFloor);
    addFlatQuad(mb, {-h, H, -h}, {h, H, -h}, {h, H, h}, {-h, H, h}, {0, -1, 0}, matWall);
    addFlatQuad(mb, {-h, 0, -h}, {h, 0, -h}, {h, H, -h}, {-h, H, -h}, {0, 0, 1}, matWall);
    addFlatQuad(mb, {-h, 0, h}, {h, 0, h}, {h, H, h}, {-h, H, h}, {0, 0, -1}, matWall);
    addFlatQuad(mb, {-h, 0, -h}, {-h, 0, h}, {-h, H, h}, {-h, H, -h}, {1, 0, 0}, matLeft);
    addFlatQuad(mb, {h, 0, -h}, {h, 0, h}, {h, H, h}, {h, H, -h}, {-1, 0, 0}, matRight);
    // Slightly below the ceiling so it never shares a plane with it (no z-fighting hits).
    const float py = H - 0.02f;
    addFlatQuad(mb, {-1.2f, py, -2.6f}, {1.2f, py, -2.6f}, {1.2f, py, -0.6f}, {-1.2f, py, -0.6f}, {0, -1, 0}, matPanel);

    const float mirrorR = 1.0f, glassR = 0.85f;
    glm::vec3 mirrorC(-2.3f + rng.uniform(-0.2f, 0.2f), mirrorR, -0.2f + rng.uniform(-0.2f, 0.2f));
    glm::vec3 glassC(2.3f + rng.uniform(-0.2f, 0.2f), glassR, 0.4f + rng.uniform(-0.2f, 0.2f));
    addUvSphere(mb, mirrorC, mirrorR, sphereN, matMirror);
    addUvSphere(mb, glassC, glassR, sphereN, matGlass);
    // Knot extent is about +-3.55 knot units in x/y: scale 0.55 keeps it inside the room.
    addTorusKnot(mb, {0.0f, 2.3f, -1.8f}, 0.55f, knotBudget, seed, matKnot);

    Light light;
    light.name = "ceiling_light";
    light.type = LightType::Point;
    light.position = {0.0f, H - 0.5f, -1.0f};
    light.color = {1.0f, 0.95f, 0.85f};
    light.intensity = 40.0f;
    scene.lights.push_back(light);

    // Wide enough to show the emissive panel above the knot and both spheres.
    scene.cameras.push_back(lookAt("room_camera", {0.0f, 2.6f, h - 0.2f}, {0.0f, 2.4f, -1.8f}, 1.2f));
    return scene;
}

Scene makeDefaultScene()
{
    return makeRoom(kDefaultTriangles, kDefaultSeed);
}

bool isProceduralSpec(const std::string& spec)
{
    return spec.rfind("proc:", 0) == 0;
}

namespace {

enum class NumParse { Ok, NotNumber, TooLarge };

// Plain decimal digits only: no sign, spaces or hex, so "1e5" and " 7" are rejected.
NumParse parseU64(const std::string& s, uint64_t& out)
{
    if (s.empty()) return NumParse::NotNumber;
    uint64_t v = 0;
    bool tooLarge = false;
    for (char c : s) {
        if (c < '0' || c > '9') return NumParse::NotNumber;
        auto d = uint64_t(c - '0');
        if (v > (std::numeric_limits<uint64_t>::max() - d) / 10)
            tooLarge = true;
        else
            v = v * 10 + d;
    }
    out = v;
    return tooLarge ? NumParse::TooLarge : NumParse::Ok;
}

} // namespace

Scene makeProcedural(const std::string& spec)
{
    auto fail = [&](const std::string& why) {
        return InputError("scene spec \"" + spec + "\": " + why +
                          " (expected proc:<room|terrain|forest|default>[:<triangles>[:<seed>]])");
    };
    if (!isProceduralSpec(spec)) throw fail("does not start with \"proc:\"");

    std::vector<std::string> parts;
    size_t start = 5;
    for (;;) {
        size_t colon = spec.find(':', start);
        parts.push_back(spec.substr(start, colon == std::string::npos ? colon : colon - start));
        if (colon == std::string::npos) break;
        start = colon + 1;
    }
    const std::string& kind = parts[0];
    if (kind != "room" && kind != "terrain" && kind != "forest" && kind != "default")
        throw fail("unknown kind \"" + kind + "\"");
    if (kind == "default") {
        if (parts.size() > 1)
            throw fail("trailing \"" + spec.substr(std::string("proc:default").size()) +
                       "\": proc:default takes no triangle count or seed"
                       " (use proc:room:<n>:<seed>)");
        return makeDefaultScene();
    }
    if (parts.size() > 3) {
        size_t junk = 5 + parts[0].size() + 1 + parts[1].size() + 1 + parts[2].size();
        throw fail("trailing \"" + spec.substr(junk) + "\" after the seed");
    }

    uint64_t count = kDefaultTriangles;
    if (parts.size() > 1) {
        NumParse r = parseU64(parts[1], count);
        if (r == NumParse::NotNumber) throw fail("triangle count \"" + parts[1] + "\" is not a whole number");
        if (r == NumParse::TooLarge || count > kMaxProceduralTriangles)
            throw fail("triangle count " + parts[1] + " is above the limit of " +
                       std::to_string(kMaxProceduralTriangles));
        if (count == 0) throw fail("triangle count \"" + parts[1] + "\" must be at least 1");
    }
    uint64_t seed = kDefaultSeed;
    if (parts.size() > 2) {
        NumParse r = parseU64(parts[2], seed);
        if (r == NumParse::NotNumber) throw fail("seed \"" + parts[2] + "\" is not a whole number");
        if (r == NumParse::TooLarge) throw fail("seed " + parts[2] + " does not fit in 64 bits");
    }
    if (kind == "room") return makeRoom(count, seed);
    if (kind == "terrain") return makeTerrain(count, seed);
    return makeForest(count, seed);
}

} // namespace grug
