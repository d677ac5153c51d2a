// Procedural scenes: determinism, triangle budgets, scene contents and spec parsing.
#include <cmath>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "geometry/Error.h"
#include "procedural/Procedural.h"

namespace grug {
namespace {

using Maker = std::function<Scene(uint64_t, uint64_t)>;

struct Kind {
    const char* name;
    Maker make;
};

const std::vector<Kind>& kinds()
{
    static const std::vector<Kind> k = {{"room", makeRoom}, {"terrain", makeTerrain}, {"forest", makeForest}};
    return k;
}

template <typename T> bool sameBytes(const std::vector<T>& a, const std::vector<T>& b)
{
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// Structural checks every procedural scene must pass.
void checkWellFormed(const Scene& s)
{
    SCOPED_TRACE(s.name);
    EXPECT_EQ(s.name.rfind("proc_", 0), 0u);
    ASSERT_NO_THROW(s.validate(s.name));
    ASSERT_FALSE(s.materials.empty());
    ASSERT_GT(s.triangleCount(), 0u);
    ASSERT_EQ(s.normals.size(), s.positions.size());
    for (const Material& m : s.materials) EXPECT_TRUE(m.doubleSided) << m.name;

    Aabb b = s.bounds();
    glm::vec3 e = b.extent();
    EXPECT_GT(e.x, 0.0f);
    EXPECT_GT(e.y, 0.0f);
    EXPECT_GT(e.z, 0.0f);
    const float scale = glm::length(e);

    for (const glm::vec3& n : s.normals) {
        ASSERT_TRUE(std::isfinite(n.x) && std::isfinite(n.y) && std::isfinite(n.z));
        ASSERT_NEAR(glm::length(n), 1.0f, 1e-3f);
    }
    size_t degenerate = 0, againstNormals = 0;
    for (const glm::uvec3& t : s.triangles) {
        ASSERT_TRUE(t.x != t.y && t.y != t.z && t.x != t.z);
        glm::dvec3 a(s.positions[t.x]), bb(s.positions[t.y]), c(s.positions[t.z]);
        glm::dvec3 g = glm::cross(bb - a, c - a);
        if (glm::length(g) <= 1e-12 * double(scale) * double(scale)) ++degenerate;
        glm::dvec3 n(s.normals[t.x] + s.normals[t.y] + s.normals[t.z]);
        if (glm::dot(g, n) <= 0.0) ++againstNormals;
    }
    EXPECT_EQ(degenerate, 0u);
    // Winding follows the normals (smoothing on displaced surfaces may flip a rare one).
    EXPECT_LE(againstNormals, s.triangleCount() / 100);

    ASSERT_FALSE(s.cameras.empty());
    for (const Camera& c : s.cameras) {
        EXPECT_NEAR(glm::length(c.forward), 1.0f, 1e-5f);
        EXPECT_NEAR(glm::length(c.up), 1.0f, 1e-5f);
        EXPECT_NEAR(glm::dot(c.forward, c.up), 0.0f, 1e-5f);
        EXPECT_GT(c.yfov, 0.1f);
        EXPECT_LT(c.yfov, 3.0f);
        // Frames the content: the scene's centre lies inside the vertical field of view.
        glm::vec3 toCenter = glm::normalize(0.5f * (b.lo + b.hi) - c.eye);
        EXPECT_GT(glm::dot(toCenter, c.forward), std::cos(0.5f * c.yfov)) << c.name;
    }
}

TEST(Procedural, SameSeedIsBitIdenticalAndSeedsDiffer)
{
    for (const Kind& k : kinds()) {
        SCOPED_TRACE(k.name);
        Scene a = k.make(5000, 3), b = k.make(5000, 3), c = k.make(5000, 4);
        EXPECT_EQ(a.name, b.name);
        EXPECT_TRUE(sameBytes(a.positions, b.positions));
        EXPECT_TRUE(sameBytes(a.normals, b.normals));
        EXPECT_TRUE(sameBytes(a.triangles, b.triangles));
        EXPECT_TRUE(sameBytes(a.triMaterial, b.triMaterial));
        EXPECT_EQ(a.contentHash(), b.contentHash());
        EXPECT_FALSE(sameBytes(a.positions, c.positions));
        EXPECT_NE(a.contentHash(), c.contentHash());
        EXPECT_NE(a.name, c.name);
    }
}

TEST(Procedural, TriangleCountsTrackTheTarget)
{
    for (const Kind& k : kinds())
        for (uint64_t target : {1000ull, 2500ull, 10000ull, 33333ull, 100000ull}) {
            SCOPED_TRACE(std::string(k.name) + " " + std::to_string(target));
            Scene s = k.make(target, 11);
            double ratio = double(s.triangleCount()) / double(target);
            EXPECT_GE(ratio, 0.9);
            EXPECT_LE(ratio, 1.1);
            checkWellFormed(s);
        }
}

TEST(Procedural, LargeTargetStaysWithinTolerance)
{
    for (const Kind& k : kinds()) {
        SCOPED_TRACE(k.name);
        Scene s = k.make(1000000, 2);
        double ratio = double(s.triangleCount()) / 1e6;
        EXPECT_GE(ratio, 0.9);
        EXPECT_LE(ratio, 1.1);
        EXPECT_NO_THROW(s.validate(s.name));
    }
}

TEST(Procedural, TinyTargetsStillMakeValidScenes)
{
    for (const Kind& k : kinds())
        for (uint64_t target : {1ull, 100ull, 500ull}) {
            SCOPED_TRACE(std::string(k.name) + " " + std::to_string(target));
            checkWellFormed(k.make(target, 1));
        }
}

TEST(Procedural, RoomHasItsLightsAndSpecialMaterials)
{
    Scene s = makeRoom(10000, 5);
    ASSERT_EQ(s.lights.size(), 1u);
    EXPECT_EQ(s.lights[0].type, LightType::Point);
    int metallic = 0, transmissive = 0, emissive = 0;
    std::vector<size_t> uses(s.materials.size(), 0);
    for (uint32_t m : s.triMaterial) ++uses[m];
    for (size_t i = 0; i < s.materials.size(); ++i) {
        const Material& m = s.materials[i];
        EXPECT_GT(uses[i], 0u) << m.name << " is never used";
        if (m.metallic >= 0.99f) {
            ++metallic;
            EXPECT_NEAR(m.roughness, 0.05f, 1e-6f);
        }
        if (m.transmission > 0.0f) {
            ++transmissive;
            EXPECT_EQ(m.transmission, 1.0f);
            EXPECT_EQ(m.ior, 1.5f);
        }
        if (glm::length(m.emissive) * m.emissiveStrength > 0.0f) ++emissive;
    }
    EXPECT_EQ(metallic, 1);
    EXPECT_EQ(transmissive, 1);
    EXPECT_EQ(emissive, 1);
    // The light and the camera are inside the closed room.
    Aabb b = s.bounds();
    for (glm::vec3 p : {s.lights[0].position, s.cameras[0].eye})
        for (int a = 0; a < 3; ++a) {
            EXPECT_GT(p[a], b.lo[a]);
            EXPECT_LT(p[a], b.hi[a]);
        }
    EXPECT_GT(s.lights[0].position.y, b.lo.y + 0.8f * (b.hi.y - b.lo.y)); // near the ceiling
}

TEST(Procedural, TerrainIsDiffuseUnderASun)
{
    Scene s = makeTerrain(20000, 9);
    ASSERT_EQ(s.lights.size(), 1u);
    EXPECT_EQ(s.lights[0].type, LightType::Directional);
    EXPECT_LT(s.lights[0].direction.y, 0.0f); // shines down
    EXPECT_NEAR(glm::length(s.lights[0].direction), 1.0f, 1e-5f);
    for (const Material& m : s.materials) {
        EXPECT_EQ(m.metallic, 0.0f) << m.name;
        EXPECT_EQ(m.transmission, 0.0f) << m.name;
        EXPECT_EQ(glm::length(m.emissive), 0.0f) << m.name;
    }
}

TEST(Procedural, ForestHasNoLights)
{
    for (uint64_t target : {1000ull, 50000ull}) {
        Scene s = makeForest(target, 2);
        EXPECT_TRUE(s.lights.empty());
        // Trees stand up from the ground: content above y = 0, nothing below.
        Aabb b = s.bounds();
        EXPECT_GE(b.lo.y, 0.0f);
        EXPECT_GT(b.hi.y, 1.0f);
    }
}

TEST(Procedural, DefaultSceneIsTheDefaultSpec)
{
    Scene a = makeDefaultScene(), b = makeProcedural("proc:default");
    Scene c = makeRoom(kDefaultTriangles, kDefaultSeed);
    EXPECT_EQ(a.name, "proc_room_20000_s1");
    EXPECT_EQ(a.name, b.name);
    EXPECT_TRUE(sameBytes(a.positions, b.positions));
    EXPECT_TRUE(sameBytes(a.triangles, b.triangles));
    EXPECT_TRUE(sameBytes(a.triMaterial, b.triMaterial));
    EXPECT_EQ(a.materials.size(), b.materials.size());
    EXPECT_EQ(a.lights.size(), b.lights.size());
    EXPECT_EQ(a.contentHash(), c.contentHash());
    EXPECT_NEAR(double(a.triangleCount()), double(kDefaultTriangles), 0.1 * double(kDefaultTriangles));
}

TEST(Procedural, SpecsPickKindCountAndSeed)
{
    EXPECT_TRUE(isProceduralSpec("proc:room"));
    EXPECT_TRUE(isProceduralSpec("proc:"));
    EXPECT_FALSE(isProceduralSpec("scene.glb"));
    EXPECT_FALSE(isProceduralSpec("proc"));
    EXPECT_FALSE(isProceduralSpec("PROC:room"));

    EXPECT_EQ(makeProcedural("proc:room").contentHash(), makeRoom(kDefaultTriangles, kDefaultSeed).contentHash());
    EXPECT_EQ(makeProcedural("proc:terrain:3000").contentHash(), makeTerrain(3000, kDefaultSeed).contentHash());
    Scene f = makeProcedural("proc:forest:4000:9");
    EXPECT_EQ(f.name, "proc_forest_4000_s9");
    EXPECT_EQ(f.contentHash(), makeForest(4000, 9).contentHash());
    EXPECT_EQ(makeProcedural("proc:terrain:2000:0").name, "proc_terrain_2000_s0");
    EXPECT_EQ(makeProcedural("proc:room:1000:18446744073709551615").name, "proc_room_1000_s18446744073709551615");
}

void expectSpecError(const std::string& spec, const std::string& badPart)
{
    SCOPED_TRACE(spec);
    try {
        makeProcedural(spec);
        ADD_FAILURE() << "no InputError for " << spec;
    } catch (const InputError& e) {
        std::string msg = e.what();
        EXPECT_NE(msg.find("\"" + spec + "\""), std::string::npos) << msg;
        EXPECT_NE(msg.find(badPart), std::string::npos) << msg;
    }
}

TEST(Procedural, BadSpecsThrowInputErrorNamingTheSpec)
{
    expectSpecError("room", "does not start");
    expectSpecError("proc:", "unknown kind \"\"");
    expectSpecError("proc:castle", "unknown kind \"castle\"");
    expectSpecError("proc:Room:1000", "unknown kind \"Room\"");
    expectSpecError("proc:room:", "triangle count \"\"");
    expectSpecError("proc:room:abc", "triangle count \"abc\"");
    expectSpecError("proc:room:-5", "triangle count \"-5\"");
    expectSpecError("proc:room:+5", "triangle count \"+5\"");
    expectSpecError("proc:room:1e5", "triangle count \"1e5\"");
    expectSpecError("proc:room: 100", "triangle count \" 100\"");
    expectSpecError("proc:room:100x", "triangle count \"100x\"");
    expectSpecError("proc:room:0", "at least 1");
    expectSpecError("proc:room:000", "at least 1");
    expectSpecError("proc:room:50000001", "above the limit");
    expectSpecError("proc:forest:99999999999999999999999", "above the limit");
    expectSpecError("proc:room:1000:", "seed \"\"");
    expectSpecError("proc:room:1000:x7", "seed \"x7\"");
    expectSpecError("proc:room:1000:-1", "seed \"-1\"");
    expectSpecError("proc:room:1000:18446744073709551616", "does not fit");
    expectSpecError("proc:room:1000:7:junk", "trailing \":junk\"");
    expectSpecError("proc:terrain:1000:7:", "trailing \":\"");
    expectSpecError("proc:default:1000", "trailing \":1000\"");
    expectSpecError("proc:default:", "trailing \":\"");
}

TEST(Procedural, DirectCallsRejectOutOfRangeTargets)
{
    for (const Kind& k : kinds()) {
        EXPECT_THROW(k.make(0, 1), InputError) << k.name;
        EXPECT_THROW(k.make(kMaxProceduralTriangles + 1, 1), InputError) << k.name;
    }
}

} // namespace
} // namespace grug
