// glTF loader: transforms, accessors, materials, cameras/lights, triangle order and the
// error paths, on small files generated into a temp dir; plus the shared benchmark scenes.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include <glm/glm.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "TestSupport.h"
#include "geometry/Error.h"
#include "scene/GltfLoader.h"

namespace grug {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr int kFloat = 5126, kU8 = 5121, kU16 = 5123, kU32 = 5125;
const double kS = std::sqrt(0.5); // sin/cos of 45 degrees: quaternions for 90-degree turns

std::string base64(const std::vector<unsigned char>& in)
{
    static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < in.size(); i += 3) {
        uint32_t v = uint32_t(in[i]) << 16;
        if (i + 1 < in.size()) v |= uint32_t(in[i + 1]) << 8;
        if (i + 2 < in.size()) v |= in[i + 2];
        out += t[(v >> 18) & 63];
        out += t[(v >> 12) & 63];
        out += i + 1 < in.size() ? t[(v >> 6) & 63] : '=';
        out += i + 2 < in.size() ? t[v & 63] : '=';
    }
    return out;
}

void writeBytes(const std::string& path, const std::string& bytes)
{
    std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
}

// Builds a glTF document and its binary buffer; writes it as .gltf+.bin or .glb.
class GltfDoc {
public:
    GltfDoc() { m_j["asset"] = {{"version", "2.0"}}; }
    json& j() { return m_j; }
    std::vector<unsigned char>& bin() { return m_bin; }

    int push(const std::string& key, json v)
    {
        m_j[key].push_back(std::move(v));
        return int(m_j[key].size()) - 1;
    }
    int addView(const void* data, size_t n, size_t stride = 0)
    {
        while (m_bin.size() % 4) m_bin.push_back(0);
        json v = {{"buffer", 0}, {"byteOffset", m_bin.size()}, {"byteLength", n}};
        if (stride) v["byteStride"] = stride;
        auto p = static_cast<const unsigned char*>(data);
        m_bin.insert(m_bin.end(), p, p + n);
        return push("bufferViews", v);
    }
    int addAccessor(int view, int comp, const std::string& type, size_t count, size_t offset = 0)
    {
        json a = {{"bufferView", view}, {"componentType", comp}, {"type", type}, {"count", count}};
        if (offset) a["byteOffset"] = offset;
        return push("accessors", a);
    }
    int addVec3(const std::vector<glm::vec3>& p)
    {
        int view = addView(p.data(), p.size() * sizeof(glm::vec3));
        return addAccessor(view, kFloat, "VEC3", p.size());
    }
    template <typename T> int addIndices(const std::vector<T>& idx)
    {
        const int comp = sizeof(T) == 1 ? kU8 : sizeof(T) == 2 ? kU16 : kU32;
        return addAccessor(addView(idx.data(), idx.size() * sizeof(T)), comp, "SCALAR", idx.size());
    }
    // A mesh of one non-indexed primitive.
    int addMesh(const std::vector<glm::vec3>& p, int material = -1)
    {
        json prim = {{"attributes", {{"POSITION", addVec3(p)}}}};
        if (material >= 0) prim["material"] = material;
        return push("meshes", {{"primitives", json::array({prim})}});
    }

    std::string writeGltf(const std::string& dir, const std::string& name)
    {
        json j = m_j;
        if (!m_bin.empty() && !j.contains("buffers")) {
            writeBytes(dir + "/" + name + ".bin", std::string(m_bin.begin(), m_bin.end()));
            j["buffers"] = {{{"uri", name + ".bin"}, {"byteLength", m_bin.size()}}};
        }
        std::string path = dir + "/" + name + ".gltf";
        writeBytes(path, j.dump(1));
        return path;
    }
    std::string writeGlb(const std::string& dir, const std::string& name)
    {
        json j = m_j;
        if (!m_bin.empty()) j["buffers"] = {{{"byteLength", m_bin.size()}}};
        std::string js = j.dump();
        while (js.size() % 4) js += ' ';
        std::string bin(m_bin.begin(), m_bin.end());
        while (bin.size() % 4) bin += '\0';
        auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
        const size_t total = 12 + 8 + js.size() + (bin.empty() ? 0 : 8 + bin.size());
        std::string out = u32(0x46546C67) + u32(2) + u32(uint32_t(total)); // "glTF", version 2
        out += u32(uint32_t(js.size())) + u32(0x4E4F534A) + js;
        if (!bin.empty()) out += u32(uint32_t(bin.size())) + u32(0x004E4942) + bin;
        std::string path = dir + "/" + name + ".glb";
        writeBytes(path, out);
        return path;
    }

private:
    json m_j;
    std::vector<unsigned char> m_bin;
};

const std::vector<glm::vec3> kTri = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};

json quat(double x, double y, double z, double w)
{
    return json::array({x, y, z, w});
}

void expectNear(const glm::vec3& a, const glm::vec3& b, const char* what, float tol = 1e-5f)
{
    EXPECT_NEAR(a.x, b.x, tol) << what;
    EXPECT_NEAR(a.y, b.y, tol) << what;
    EXPECT_NEAR(a.z, b.z, tol) << what;
}

glm::vec3 vertex(const Scene& s, size_t tri, int k)
{
    return s.positions[s.triangles[tri][k]];
}

// Loads and returns the InputError message ("" and a failure when nothing is thrown).
std::string loadError(const std::string& path)
{
    try {
        loadGltf(path);
    } catch (const InputError& e) {
        return e.what();
    }
    ADD_FAILURE() << "no InputError for " << path;
    return {};
}

#define EXPECT_INPUT_ERROR(path, phrase)                                                                               \
    do {                                                                                                               \
        const std::string p_ = (path);                                                                                 \
        const std::string m_ = loadError(p_);                                                                          \
        EXPECT_EQ(m_.rfind(p_, 0), 0u) << "message does not start with the path: " << m_;                              \
        EXPECT_NE(m_.find(phrase), std::string::npos) << "missing '" << (phrase) << "': " << m_;                       \
    } while (0)

TEST(GltfLoader, NodeHierarchyMatrixAndTrs)
{
    GltfDoc d;
    int mesh = d.addMesh(kTri);
    // Node 0 is the second root, to show the walk follows scene.nodes, not node indices.
    d.push("nodes", {{"mesh", mesh}, {"translation", {0, 0, -50}}});
    // Root: matrix = T(10,0,0) * S(2), column-major.
    d.push("nodes", {{"mesh", mesh}, {"children", {2}}, {"matrix", {2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 10, 0, 0, 1}}});
    // Child: T(0,1,0) * Rz(90).
    d.push("nodes", {{"mesh", mesh}, {"children", {3}}, {"translation", {0, 1, 0}}, {"rotation", quat(0, 0, kS, kS)}});
    // Grandchild: T(0,0,5) * S(1,1,3).
    d.push("nodes", {{"mesh", mesh}, {"translation", {0, 0, 5}}, {"scale", {1, 1, 3}}});
    d.push("scenes", {{"nodes", {1, 0}}});
    d.j()["scene"] = 0;
    Scene s = loadGltf(d.writeGltf(test::makeTempDir("gltf"), "hier"));

    ASSERT_EQ(s.triangleCount(), 4u);
    EXPECT_EQ(s.name, "hier");
    // Root: (1,0,0) -> (12,0,0).
    expectNear(vertex(s, 0, 0), {10, 0, 0}, "root v0");
    expectNear(vertex(s, 0, 1), {12, 0, 0}, "root v1");
    expectNear(vertex(s, 0, 2), {10, 2, 0}, "root v2");
    // Child: Rz maps (x,y,z) -> (-y,x,z), then +Y, then *2 and +X10.
    expectNear(vertex(s, 1, 0), {10, 2, 0}, "child v0");
    expectNear(vertex(s, 1, 1), {10, 4, 0}, "child v1");
    expectNear(vertex(s, 1, 2), {8, 2, 0}, "child v2");
    // Grandchild: z scaled by 3 and moved by 5 before the child's transform.
    expectNear(vertex(s, 2, 1), {10, 4, 10}, "grandchild v1");
    expectNear(vertex(s, 2, 2), {8, 2, 10}, "grandchild v2");
    // The other root comes last.
    expectNear(vertex(s, 3, 1), {1, 0, -50}, "second root v1");
    EXPECT_TRUE(s.normals.empty());
    EXPECT_EQ(s.materials.size(), 1u);
}

TEST(GltfLoader, TriangleOrderAcrossRootsChildrenAndPrimitives)
{
    GltfDoc d;
    for (int m = 0; m < 6; ++m) d.push("materials", {{"name", "m" + std::to_string(m)}});
    auto prim = [&](int mat) { return json{{"attributes", {{"POSITION", d.addVec3(kTri)}}}, {"material", mat}}; };
    int meshA = d.push("meshes", {{"primitives", {prim(0), prim(1)}}});
    int meshB = d.push("meshes", {{"primitives", {prim(2)}}});
    int meshC = d.push("meshes", {{"primitives", {prim(3), prim(4)}}});
    int meshD = d.push("meshes", {{"primitives", {prim(5)}}});
    // No "scenes": roots are the nodes nobody lists as a child, in index order.
    d.push("nodes", {{"mesh", meshA}, {"children", {2, 3}}}); // 0: root
    d.push("nodes", {{"mesh", meshD}});                       // 1: root
    d.push("nodes", {{"mesh", meshB}, {"children", {4}}});    // 2: child of 0
    d.push("nodes", {{"mesh", meshC}});                       // 3: child of 0
    d.push("nodes", {{"mesh", meshB}});                       // 4: child of 2
    Scene s = loadGltf(d.writeGlb(test::makeTempDir("gltf"), "order"));
    // Pre-order: 0 (A: m0 m1), 2 (B: m2), 4 (B: m2), 3 (C: m3 m4), 1 (D: m5).
    EXPECT_EQ(s.triMaterial, (std::vector<uint32_t>{0, 1, 2, 2, 3, 4, 5}));
    EXPECT_EQ(s.materials.size(), 6u);
}

TEST(GltfLoader, DefaultSceneIsHonoured)
{
    GltfDoc d;
    d.push("materials", json::object());
    d.push("materials", json::object());
    d.push("nodes", {{"mesh", d.addMesh(kTri, 0)}});
    d.push("nodes", {{"mesh", d.addMesh(kTri, 1)}});
    d.push("scenes", {{"nodes", {0}}});
    d.push("scenes", {{"nodes", {1}}});
    d.j()["scene"] = 1;
    Scene s = loadGltf(d.writeGltf(test::makeTempDir("gltf"), "scenes"));
    EXPECT_EQ(s.triMaterial, (std::vector<uint32_t>{1}));
}

TEST(GltfLoader, IndexedU8U16U32AndNonIndexed)
{
    GltfDoc d;
    const std::vector<glm::vec3> quad = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
    int pos = d.addVec3(quad);
    auto indexed = [&](int acc) { return json{{"attributes", {{"POSITION", pos}}}, {"indices", acc}, {"mode", 4}}; };
    json prims = {indexed(d.addIndices(std::vector<uint8_t>{0, 1, 2, 2, 1, 3})),
                  indexed(d.addIndices(std::vector<uint16_t>{0, 1, 2, 2, 1, 3})),
                  indexed(d.addIndices(std::vector<uint32_t>{0, 1, 2, 2, 1, 3})),
                  {{"attributes", {{"POSITION", d.addVec3({{0, 0, 1}, {1, 0, 1}, {0, 1, 1}})}}}}};
    d.push("nodes", {{"mesh", d.push("meshes", {{"primitives", prims}})}});
    Scene s = loadGltf(d.writeGltf(test::makeTempDir("gltf"), "indexed"));
    ASSERT_EQ(s.triangleCount(), 7u);
    ASSERT_EQ(s.positions.size(), 15u); // one vertex block per primitive
    for (uint32_t p = 0; p < 3; ++p) {
        EXPECT_EQ(s.triangles[2 * p], glm::uvec3(4 * p + 0, 4 * p + 1, 4 * p + 2)) << p;
        EXPECT_EQ(s.triangles[2 * p + 1], glm::uvec3(4 * p + 2, 4 * p + 1, 4 * p + 3)) << p;
    }
    EXPECT_EQ(s.triangles[6], glm::uvec3(12, 13, 14));
    expectNear(vertex(s, 1, 2), {1, 1, 0}, "u8 quad corner");
    expectNear(vertex(s, 6, 2), {0, 1, 1}, "non-indexed");
}

TEST(GltfLoader, ByteStrideAndOffsets)
{
    GltfDoc d;
    // 8 bytes of padding, then interleaved position+normal, 28-byte stride (4 spare bytes).
    std::vector<float> data(2, -7.0f);
    const glm::vec3 p[3] = {{0, 0, 0}, {2, 0, 0}, {0, 3, 0}};
    for (const auto& v : p) data.insert(data.end(), {v.x, v.y, v.z, 0.0f, 0.0f, 1.0f, -9.0f});
    d.addView(data.data(), data.size() * 4); // view 0: whole thing, unused
    json view = {{"buffer", 0}, {"byteOffset", 8}, {"byteLength", 3 * 28}, {"byteStride", 28}};
    int v = d.push("bufferViews", view);
    int posAcc = d.addAccessor(v, kFloat, "VEC3", 3);
    int nrmAcc = d.addAccessor(v, kFloat, "VEC3", 3, 12);
    // Indices with an accessor byteOffset: skip two leading u16 values.
    int iv = d.addView(std::vector<uint16_t>{99, 99, 2, 1, 0, 0}.data(), 12);
    int idxAcc = d.addAccessor(iv, kU16, "SCALAR", 3, 4);
    d.push("meshes",
           {{"primitives", {{{"attributes", {{"POSITION", posAcc}, {"NORMAL", nrmAcc}}}, {"indices", idxAcc}}}}});
    d.push("nodes", {{"mesh", 0}});
    Scene s = loadGltf(d.writeGlb(test::makeTempDir("gltf"), "stride"));
    ASSERT_EQ(s.triangleCount(), 1u);
    EXPECT_EQ(s.triangles[0], glm::uvec3(2, 1, 0));
    expectNear(s.positions[1], {2, 0, 0}, "p1");
    expectNear(s.positions[2], {0, 3, 0}, "p2");
    ASSERT_EQ(s.normals.size(), 3u);
    expectNear(s.normals[2], {0, 0, 1}, "n2");
}

TEST(GltfLoader, InstancedMeshIsEmittedPerNode)
{
    GltfDoc d;
    int mesh = d.addMesh(kTri);
    d.push("nodes", {{"mesh", mesh}, {"translation", {5, 0, 0}}});
    d.push("nodes", {{"mesh", mesh}, {"translation", {0, 0, 7}}});
    d.push("scenes", {{"nodes", {0, 1}}});
    Scene s = loadGltf(d.writeGltf(test::makeTempDir("gltf"), "inst"));
    ASSERT_EQ(s.triangleCount(), 2u);
    EXPECT_EQ(s.positions.size(), 6u);
    expectNear(vertex(s, 0, 1), {6, 0, 0}, "instance 0");
    expectNear(vertex(s, 1, 1), {1, 0, 7}, "instance 1");
    EXPECT_EQ(s.triMaterial[0], s.triMaterial[1]);
}

TEST(GltfLoader, NormalsAndMirroring)
{
    GltfDoc d;
    int pos = d.addVec3(kTri);
    const float r = float(kS);
    int nrm = d.addVec3({{r, r, 0}, {r, r, 0}, {0, 0, 1}});
    d.push("meshes", {{"primitives", {{{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}}}}}}});
    // Non-uniform scale: normals follow the inverse-transpose; x mirrored: winding flips.
    d.push("nodes", {{"mesh", 0}, {"scale", {-2, 1, 1}}});
    Scene s = loadGltf(d.writeGltf(test::makeTempDir("gltf"), "normals"));
    ASSERT_EQ(s.triangleCount(), 1u);
    EXPECT_EQ(s.triangles[0], glm::uvec3(0, 2, 1));
    ASSERT_EQ(s.normals.size(), 3u);
    // (1,1,0)/sqrt2 through diag(-1/2, 1, 1): direction (-0.5, 1, 0).
    expectNear(s.normals[0], glm::normalize(glm::vec3(-0.5f, 1.0f, 0.0f)), "n0");
    expectNear(s.normals[2], {0, 0, 1}, "n2");
    // Geometric normal of the stored (re-wound) triangle agrees with the vertex normal.
    glm::vec3 g = glm::cross(vertex(s, 0, 1) - vertex(s, 0, 0), vertex(s, 0, 2) - vertex(s, 0, 0));
    EXPECT_GT(g.z, 0.0f);
}

TEST(GltfLoader, MixedNormalsAreDroppedWithWarning)
{
    GltfDoc d;
    int nrm = d.addVec3({{0, 0, 1}, {0, 0, 1}, {0, 0, 1}});
    json with = {{"attributes", {{"POSITION", d.addVec3(kTri)}, {"NORMAL", nrm}}}};
    json without = {{"attributes", {{"POSITION", d.addVec3(kTri)}}}};
    d.push("meshes", {{"primitives", {with, without}}});
    d.push("nodes", {{"mesh", 0}});
    Scene s = loadGltf(d.writeGltf(test::makeTempDir("gltf"), "mixed"));
    EXPECT_EQ(s.triangleCount(), 2u);
    EXPECT_TRUE(s.normals.empty());
    ASSERT_EQ(s.warnings.size(), 1u);
    EXPECT_NE(s.warnings[0].find("normals dropped"), std::string::npos) << s.warnings[0];
}

TEST(GltfLoader, StripAndFanAreTriangulated)
{
    GltfDoc d;
    int pos = d.addVec3({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 1, 0}});
    d.push("meshes", {{"primitives",
                       {{{"attributes", {{"POSITION", pos}}}, {"mode", 5}},
                        {{"attributes", {{"POSITION", pos}}}, {"mode", 6}}}}});
    d.push("nodes", {{"mesh", 0}});
    Scene s = loadGltf(d.writeGltf(test::makeTempDir("gltf"), "strip"));
    ASSERT_EQ(s.triangleCount(), 6u);
    EXPECT_EQ(s.triangles[0], glm::uvec3(0, 1, 2));
    EXPECT_EQ(s.triangles[1], glm::uvec3(1, 3, 2)); // spec: {v_i, v_i+1+i%2, v_i+2-i%2}
    EXPECT_EQ(s.triangles[2], glm::uvec3(2, 3, 4));
    EXPECT_EQ(s.triangles[3], glm::uvec3(6, 7, 5)); // fan: {v1, v2, v0}
    EXPECT_EQ(s.triangles[5], glm::uvec3(8, 9, 5));
}

TEST(GltfLoader, MaterialsExtensionsAndDefaults)
{
    GltfDoc d;
    d.push("materials",
           {{"name", "full"},
            {"pbrMetallicRoughness",
             {{"baseColorFactor", {0.1, 0.2, 0.3, 0.4}}, {"metallicFactor", 0.25}, {"roughnessFactor", 0.75}}},
            {"emissiveFactor", {1, 0.5, 0.25}},
            {"doubleSided", true},
            {"extensions",
             {{"KHR_materials_emissive_strength", {{"emissiveStrength", 17}}},
              {"KHR_materials_transmission", {{"transmissionFactor", 1}}},
              {"KHR_materials_ior", {{"ior", 2.5}}},
              {"KHR_materials_specular", {{"specularFactor", 0.5}}}}}});
    d.push("materials", {{"name", "bare"}});
    auto prim = [&](int mat) {
        json p = {{"attributes", {{"POSITION", d.addVec3(kTri)}}}};
        if (mat >= 0) p["material"] = mat;
        return p;
    };
    d.push("meshes", {{"primitives", {prim(0), prim(-1), prim(1), prim(-1)}}});
    d.push("nodes", {{"mesh", 0}});
    Scene s = loadGltf(d.writeGltf(test::makeTempDir("gltf"), "mat"));
    ASSERT_EQ(s.materials.size(), 3u); // the default is appended once
    EXPECT_EQ(s.triMaterial, (std::vector<uint32_t>{0, 2, 1, 2}));
    const Material& f = s.materials[0];
    EXPECT_EQ(f.name, "full");
    expectNear(f.baseColor, {0.1f, 0.2f, 0.3f}, "baseColor");
    EXPECT_FLOAT_EQ(f.alpha, 0.4f);
    EXPECT_FLOAT_EQ(f.metallic, 0.25f);
    EXPECT_FLOAT_EQ(f.roughness, 0.75f);
    expectNear(f.emissive, {1, 0.5f, 0.25f}, "emissive");
    EXPECT_FLOAT_EQ(f.emissiveStrength, 17.0f);
    EXPECT_FLOAT_EQ(f.transmission, 1.0f);
    EXPECT_FLOAT_EQ(f.ior, 2.5f);
    EXPECT_FLOAT_EQ(f.specular, 0.5f);
    EXPECT_TRUE(f.doubleSided);
    for (size_t i : {size_t(1), size_t(2)}) {
        const Material& m = s.materials[i];
        expectNear(m.baseColor, {1, 1, 1}, "default baseColor");
        EXPECT_FLOAT_EQ(m.alpha, 1.0f);
        EXPECT_FLOAT_EQ(m.metallic, 1.0f) << "glTF default metallic is 1";
        EXPECT_FLOAT_EQ(m.roughness, 1.0f);
        expectNear(m.emissive, {0, 0, 0}, "default emissive");
        EXPECT_FLOAT_EQ(m.emissiveStrength, 1.0f);
        EXPECT_FLOAT_EQ(m.transmission, 0.0f);
        EXPECT_FLOAT_EQ(m.ior, 1.5f);
        EXPECT_FLOAT_EQ(m.specular, 1.0f);
        EXPECT_FALSE(m.doubleSided);
    }
    EXPECT_EQ(s.materials[1].name, "bare");
    EXPECT_EQ(s.materials[2].name, "default");
}

TEST(GltfLoader, CamerasAndPunctualLights)
{
    GltfDoc d;
    d.j()["extensionsUsed"] = {"KHR_lights_punctual"};
    d.j()["extensions"]["KHR_lights_punctual"]["lights"] = {
        {{"name", "bulb"}, {"type", "point"}, {"color", {1, 0.5, 0.25}}, {"intensity", 3}, {"range", 7}},
        {{"name", "spot"}, {"type", "spot"}, {"spot", {{"innerConeAngle", 0.1}, {"outerConeAngle", 0.5}}}},
        {{"name", "sun"}, {"type", "directional"}, {"intensity", 2}},
        {{"name", "lonely"}, {"type", "point"}}};
    d.push("cameras", {{"name", "Main"},
                       {"type", "perspective"},
                       {"perspective", {{"yfov", 0.5}, {"aspectRatio", 1.5}, {"znear", 0.1}}}});
    d.push("cameras", {{"type", "perspective"}, {"perspective", {{"yfov", 0.9}, {"znear", 0.1}}}});
    auto light = [](int i) { return json{{"KHR_lights_punctual", {{"light", i}}}}; };
    d.push("nodes", {{"translation", {10, 0, 0}}, {"children", {1, 2, 3, 4}}});
    d.push("nodes", {{"camera", 0}, {"translation", {1, 2, 3}}, {"rotation", quat(0, kS, 0, kS)}});
    d.push("nodes", {{"camera", 1}, {"name", "nodeB"}});
    d.push("nodes", {{"translation", {0, 5, 0}}, {"extensions", light(0)}});
    d.push("nodes", {{"translation", {1, 1, 1}}, {"rotation", quat(-kS, 0, 0, kS)}, {"extensions", light(1)}});
    d.push("nodes", {{"scale", {3, 3, 3}}, {"rotation", quat(0, kS, 0, kS)}, {"extensions", light(2)}});
    d.push("scenes", {{"nodes", {0, 5}}});
    const std::string path = d.writeGltf(test::makeTempDir("gltf"), "camlight");
    Scene s = loadGltf(path);

    ASSERT_EQ(s.cameras.size(), 2u);
    const Camera& c = s.cameras[0];
    EXPECT_EQ(c.name, "Main");
    expectNear(c.eye, {11, 2, 3}, "eye");
    expectNear(c.forward, {-1, 0, 0}, "forward"); // -Z turned 90 degrees about +Y
    expectNear(c.up, {0, 1, 0}, "up");
    EXPECT_FLOAT_EQ(c.yfov, 0.5f);
    EXPECT_FLOAT_EQ(c.aspect, 1.5f);
    EXPECT_EQ(s.cameras[1].name, "nodeB"); // unnamed camera: the node's name
    EXPECT_FLOAT_EQ(s.cameras[1].aspect, 0.0f);

    ASSERT_EQ(s.lights.size(), 3u);
    EXPECT_EQ(s.lights[0].type, LightType::Point);
    expectNear(s.lights[0].position, {10, 5, 0}, "point position");
    expectNear(s.lights[0].color, {1, 0.5f, 0.25f}, "point colour");
    EXPECT_FLOAT_EQ(s.lights[0].intensity, 3.0f);
    EXPECT_FLOAT_EQ(s.lights[0].range, 7.0f);
    EXPECT_EQ(s.lights[1].type, LightType::Spot);
    expectNear(s.lights[1].position, {11, 1, 1}, "spot position");
    expectNear(s.lights[1].direction, {0, -1, 0}, "spot direction");
    EXPECT_FLOAT_EQ(s.lights[1].innerCone, 0.1f);
    EXPECT_FLOAT_EQ(s.lights[1].outerCone, 0.5f);
    expectNear(s.lights[1].color, {1, 1, 1}, "default colour");
    EXPECT_EQ(s.lights[2].type, LightType::Directional);
    expectNear(s.lights[2].direction, {-1, 0, 0}, "sun direction is unit despite the scale");
    ASSERT_EQ(s.warnings.size(), 1u);
    EXPECT_NE(s.warnings[0].find("lonely"), std::string::npos) << s.warnings[0];

    // Picking a camera by name moves it to the front; by node name works too.
    EXPECT_EQ(loadGltf(path, LoadOptions{"nodeB"}).cameras[0].name, "nodeB");
    try {
        loadGltf(path, LoadOptions{"Nope"});
        ADD_FAILURE() << "unknown camera name accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("no camera named 'Nope'"), std::string::npos) << e.what();
    }
}

TEST(GltfLoader, GlbMatchesGltfAndExtensionIsCaseInsensitive)
{
    GltfDoc d;
    d.push("nodes", {{"mesh", d.addMesh(kTri)}, {"translation", {1, 2, 3}}});
    const std::string dir = test::makeTempDir("gltf");
    Scene a = loadGltf(d.writeGltf(dir, "same"));
    fs::rename(d.writeGlb(dir, "same"), dir + "/SAME.GLB");
    Scene b = loadGltf(dir + "/SAME.GLB");
    EXPECT_EQ(a.positions, b.positions);
    EXPECT_EQ(a.triangles, b.triangles);
    EXPECT_EQ(a.contentHash(), b.contentHash());
}

TEST(GltfLoader, DataUrisAndUndecodableImagesLoad)
{
    GltfDoc d;
    d.push("nodes", {{"mesh", d.addMesh(kTri)}});
    d.j()["buffers"] = {
        {{"uri", "data:application/octet-stream;base64," + base64(d.bin())}, {"byteLength", d.bin().size()}}};
    const std::string dir = test::makeTempDir("gltf");
    writeBytes(dir + "/garbage.png", "this is not a png");
    d.push("images", {{"uri", "garbage.png"}});
    d.push("images", {{"uri", "data:image/png;base64," + base64({1, 2, 3, 4})}});
    d.push("images", {{"uri", "missing.png"}});
    Scene s = loadGltf(d.writeGltf(dir, "datauri"));
    EXPECT_EQ(s.triangleCount(), 1u);
}

TEST(GltfLoader, PointsAndLinesAreSkippedWithWarning)
{
    GltfDoc d;
    int pos = d.addVec3(kTri);
    d.push("meshes", {{"name", "mixed"},
                      {"primitives",
                       {{{"attributes", {{"POSITION", pos}}}},
                        {{"attributes", {{"POSITION", pos}}}, {"mode", 0}},
                        {{"attributes", {{"POSITION", pos}}}, {"mode", 1}}}}});
    d.push("nodes", {{"mesh", 0}});
    Scene s = loadGltf(d.writeGltf(test::makeTempDir("gltf"), "points"));
    EXPECT_EQ(s.triangleCount(), 1u);
    ASSERT_EQ(s.warnings.size(), 2u);
    EXPECT_NE(s.warnings[0].find("mesh 0 'mixed' primitive 1"), std::string::npos) << s.warnings[0];
    EXPECT_NE(s.warnings[0].find("POINTS"), std::string::npos) << s.warnings[0];
    EXPECT_NE(s.warnings[1].find("primitive 2"), std::string::npos) << s.warnings[1];
}

// ---- errors ----

TEST(GltfLoaderErrors, MissingFileAndWrongExtension)
{
    const std::string dir = test::makeTempDir("gltf");
    EXPECT_INPUT_ERROR(dir + "/nothere.glb", "file not found");
    writeBytes(dir + "/scene.obj", "o x");
    EXPECT_INPUT_ERROR(dir + "/scene.obj", "not a glTF file");
}

TEST(GltfLoaderErrors, TruncatedGlb)
{
    GltfDoc d;
    d.push("nodes", {{"mesh", d.addMesh(kTri)}});
    const std::string dir = test::makeTempDir("gltf");
    const std::string path = d.writeGlb(dir, "cut");
    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    in.close();
    writeBytes(path, bytes.substr(0, bytes.size() / 2));
    EXPECT_INPUT_ERROR(path, "truncated");
    writeBytes(path, bytes.substr(0, 7));
    EXPECT_INPUT_ERROR(path, "truncated");
}

TEST(GltfLoaderErrors, MalformedJson)
{
    const std::string dir = test::makeTempDir("gltf");
    writeBytes(dir + "/bad.gltf", "{ \"asset\": { \"version\": \"2.0\" }, \"nodes\": [ {");
    EXPECT_INPUT_ERROR(dir + "/bad.gltf", "malformed");
    writeBytes(dir + "/empty.gltf", "");
    EXPECT_INPUT_ERROR(dir + "/empty.gltf", "empty");
}

TEST(GltfLoaderErrors, NonFiniteVertices)
{
    using Lim = std::numeric_limits<float>;
    for (float bad : {Lim::quiet_NaN(), Lim::infinity(), -Lim::infinity()}) {
        GltfDoc d;
        d.push("meshes", json{{"name", "m"}, {"primitives", json::array()}}); // mesh 0: empty
        std::vector<glm::vec3> p = kTri;
        p[2].y = bad;
        d.push("nodes", {{"mesh", d.addMesh(p)}});
        const std::string path = d.writeGltf(test::makeTempDir("gltf"), "nan");
        EXPECT_INPUT_ERROR(path, "mesh 1 '' primitive 0 POSITION value 2 is not finite");
    }
}

TEST(GltfLoaderErrors, IndexOutOfRange)
{
    GltfDoc d;
    int pos = d.addVec3(kTri);
    int idx = d.addIndices(std::vector<uint16_t>{0, 1, 7});
    d.push("meshes", {{"primitives", {{{"attributes", {{"POSITION", pos}}}, {"indices", idx}}}}});
    d.push("nodes", {{"mesh", 0}});
    EXPECT_INPUT_ERROR(d.writeGltf(test::makeTempDir("gltf"), "range"),
                       "mesh 0 '' primitive 0 index 7 is out of range (vertex count 3)");
}

TEST(GltfLoaderErrors, BufferUriOutsideSceneFolder)
{
    GltfDoc d;
    d.push("nodes", {{"mesh", d.addMesh(kTri)}});
    const std::string dir = test::makeTempDir("gltf");
    fs::create_directories(dir + "/inner");
    writeBytes(dir + "/outside.bin", std::string(d.bin().begin(), d.bin().end())); // exists!
    d.j()["buffers"] = {{{"uri", "../outside.bin"}, {"byteLength", d.bin().size()}}};
    const std::string path = d.writeGltf(dir + "/inner", "escape");
    EXPECT_INPUT_ERROR(path, "outside the scene folder");
    EXPECT_INPUT_ERROR(path, "../outside.bin");
}

TEST(GltfLoaderErrors, ImageUriOutsideSceneFolder)
{
    GltfDoc d;
    d.push("nodes", {{"mesh", d.addMesh(kTri)}});
    const std::string dir = test::makeTempDir("gltf");
    fs::create_directories(dir + "/inner");
    writeBytes(dir + "/secret.png", "not really a png");
    d.push("images", {{"uri", "../secret.png"}});
    const std::string path = d.writeGlb(dir + "/inner", "peek");
    EXPECT_INPUT_ERROR(path, "outside the scene folder");
    EXPECT_INPUT_ERROR(path, "../secret.png");
}

TEST(GltfLoaderErrors, AccessorAndBufferViewBeyondBuffer)
{
    const std::string dir = test::makeTempDir("gltf");
    {
        GltfDoc d;
        d.push("nodes", {{"mesh", d.addMesh(kTri)}});
        d.j()["accessors"][0]["count"] = 4; // one vertex past the view
        EXPECT_INPUT_ERROR(d.writeGltf(dir, "acc"), "beyond the end of bufferView");
    }
    {
        GltfDoc d;
        d.push("nodes", {{"mesh", d.addMesh(kTri)}});
        d.j()["accessors"][0]["byteOffset"] = 4;
        EXPECT_INPUT_ERROR(d.writeGlb(dir, "offset"), "beyond the end of bufferView");
    }
    {
        GltfDoc d;
        d.push("nodes", {{"mesh", d.addMesh(kTri)}});
        d.j()["bufferViews"][0]["byteLength"] = 400;
        d.j()["accessors"][0]["count"] = 30;
        EXPECT_INPUT_ERROR(d.writeGltf(dir, "view"), "outside its buffer");
    }
}

TEST(GltfLoaderErrors, WrongComponentTypesAndSparse)
{
    const std::string dir = test::makeTempDir("gltf");
    {
        GltfDoc d;
        d.push("nodes", {{"mesh", d.addMesh(kTri)}});
        d.j()["accessors"][0]["componentType"] = kU16;
        EXPECT_INPUT_ERROR(d.writeGltf(dir, "postype"), "POSITION must be float VEC3");
    }
    {
        GltfDoc d;
        int pos = d.addVec3(kTri);
        int view = d.addView(std::vector<float>{0, 1, 2}.data(), 12);
        int idx = d.addAccessor(view, kFloat, "SCALAR", 3);
        d.push("meshes", {{"primitives", {{{"attributes", {{"POSITION", pos}}}, {"indices", idx}}}}});
        d.push("nodes", {{"mesh", 0}});
        EXPECT_INPUT_ERROR(d.writeGltf(dir, "idxtype"), "indices must be SCALAR UNSIGNED_BYTE");
    }
    {
        GltfDoc d;
        d.push("nodes", {{"mesh", d.addMesh(kTri)}});
        int iv = d.addView(std::vector<uint16_t>{0, 0}.data(), 4);
        int vv = d.addView(kTri.data(), 12);
        d.j()["accessors"][0]["sparse"] = {
            {"count", 1}, {"indices", {{"bufferView", iv}, {"componentType", kU16}}}, {"values", {{"bufferView", vv}}}};
        EXPECT_INPUT_ERROR(d.writeGltf(dir, "sparse"), "sparse accessors are not supported");
    }
    {
        GltfDoc d;
        d.push("nodes", {{"mesh", d.addMesh(kTri)}});
        d.j()["accessors"][0].erase("bufferView");
        EXPECT_INPUT_ERROR(d.writeGltf(dir, "noview"), "without a bufferView");
    }
    {
        GltfDoc d;
        d.push("nodes", {{"mesh", d.addMesh(kTri)}});
        d.j()["extensionsRequired"] = {"KHR_draco_mesh_compression"};
        EXPECT_INPUT_ERROR(d.writeGltf(dir, "draco"), "KHR_draco_mesh_compression");
    }
}

TEST(GltfLoaderErrors, NodeCycle)
{
    GltfDoc d;
    d.push("nodes", {{"children", {1}}});
    d.push("nodes", {{"children", {0}}, {"mesh", d.addMesh(kTri)}});
    d.push("scenes", {{"nodes", {0}}});
    EXPECT_INPUT_ERROR(d.writeGltf(test::makeTempDir("gltf"), "cycle"), "reached twice");
}

// ---- the shared benchmark scenes (exact counts from their PROVENANCE.md) ----

const Material* findMaterial(const Scene& s, bool (*pred)(const Material&))
{
    auto it = std::find_if(s.materials.begin(), s.materials.end(), pred);
    return it == s.materials.end() ? nullptr : &*it;
}

TEST(GltfLoaderSharedScenes, CornellBox)
{
    GRUG_REQUIRE_SHARED_SCENE(path, "cornell_box.glb");
    Scene s = loadGltf(path);
    EXPECT_EQ(s.triangleCount(), 36u);
    EXPECT_EQ(s.materials.size(), 8u);
    EXPECT_TRUE(s.normals.empty());
    EXPECT_TRUE(s.warnings.empty());
    const Material* light = findMaterial(s, [](const Material& m) { return m.emissiveStrength == 17.0f; });
    ASSERT_NE(light, nullptr);
    EXPECT_EQ(light->name, "light");
    EXPECT_NEAR(light->emissive.x, 1.0f, 1e-6);
    Aabb b = s.bounds();
    EXPECT_NEAR(b.lo.x, -1.02f, 1e-4);
    EXPECT_NEAR(b.hi.y, 1.99f, 1e-4);
}

TEST(GltfLoaderSharedScenes, CornellBoxSpheres)
{
    GRUG_REQUIRE_SHARED_SCENE(path, "cornell_box_spheres.glb");
    Scene s = loadGltf(path);
    EXPECT_EQ(s.triangleCount(), 2188u);
    EXPECT_EQ(s.materials.size(), 8u);
    EXPECT_EQ(s.normals.size(), s.positions.size());
    EXPECT_NE(findMaterial(s, [](const Material& m) { return m.metallic == 1.0f; }), nullptr);
    const Material* glass = findMaterial(s, [](const Material& m) { return m.transmission == 1.0f; });
    ASSERT_NE(glass, nullptr);
    EXPECT_FLOAT_EQ(glass->ior, 2.5f);
}

TEST(GltfLoaderSharedScenes, SponzaDabrovic)
{
    GRUG_REQUIRE_SHARED_SCENE(path, "sponza_dabrovic.glb");
    Scene s = loadGltf(path);
    EXPECT_EQ(s.triangleCount(), 66454u);
    EXPECT_EQ(s.materials.size(), 20u);
    ASSERT_EQ(s.cameras.size(), 1u);
    EXPECT_EQ(s.cameras[0].name, "Camera01");
    expectNear(s.cameras[0].eye, {0.150f, 1.558f, -1.378f}, "sponza eye", 2e-3f);
    ASSERT_EQ(s.lights.size(), 1u);
    EXPECT_EQ(s.lights[0].type, LightType::Point);
    EXPECT_NEAR(s.lights[0].position.y, 56.1f, 0.05f);
}

TEST(GltfLoaderSharedScenes, StanfordBunny)
{
    GRUG_REQUIRE_SHARED_SCENE(path, "stanford_bunny.glb");
    Scene s = loadGltf(path);
    EXPECT_EQ(s.triangleCount(), 69451u);
    EXPECT_EQ(s.positions.size(), 35947u);
    EXPECT_EQ(s.materials.size(), 1u);
}

TEST(GltfLoaderSharedScenes, OtherScenesHaveExactCounts)
{
    GRUG_REQUIRE_SHARED_SCENE(dir, "");
    const std::pair<const char*, size_t> scenes[] = {
        {"sibenik.glb", 75284}, {"conference.glb", 331179}, {"stanford_dragon_100k.glb", 100000}};
    for (const auto& [file, tris] : scenes) {
        if (!fs::exists(dir + file)) continue; // only the four above are required
        EXPECT_EQ(loadGltf(dir + file).triangleCount(), tris) << file;
    }
}

} // namespace
} // namespace grug
