// glTF -> grug::Scene. tinygltf parses; everything it does not check (accessor bounds,
// index ranges, finiteness, URI containment) is checked here so that a bad file is an
// InputError naming the file, never a crash. Choices are documented in GltfLoader.h.
#include "scene/GltfLoader.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include <glm/gtc/quaternion.hpp>
#include <tiny_gltf.h>

#include "geometry/Error.h"

namespace grug {
namespace {

namespace fs = std::filesystem;

// ---- file access: tinygltf may only read files inside the scene folder ----

struct FsGuard {
    fs::path folder;                  // canonical folder of the scene file
    std::string baseDir;              // the string tinygltf joins relative URIs to
    std::vector<std::string> refused; // URIs that resolved outside `folder`
};

fs::path resolve(const std::string& p)
{
    std::error_code ec;
    fs::path abs = fs::absolute(p, ec);
    if (ec) return {};
    fs::path c = fs::weakly_canonical(abs, ec);
    return ec ? fs::path() : c;
}

bool isInside(const fs::path& p, const fs::path& folder)
{
    auto pit = p.begin();
    for (auto fit = folder.begin(); fit != folder.end(); ++fit, ++pit)
        if (pit == p.end() || *pit != *fit) return false;
    return pit != p.end();
}

// tinygltf tries <baseDir>/<uri> and then ./<uri>; only the first is the file's own
// reference, so only it is reported (the cwd fallback is refused silently).
void noteRefusal(FsGuard& g, const std::string& candidate)
{
    const std::string prefix = g.baseDir + "/";
    if (candidate.compare(0, prefix.size(), prefix) != 0) return;
    std::string uri = candidate.substr(prefix.size());
    if (std::find(g.refused.begin(), g.refused.end(), uri) == g.refused.end()) g.refused.push_back(uri);
}

bool guardedFileExists(const std::string& path, void* user)
{
    auto& g = *static_cast<FsGuard*>(user);
    fs::path c = resolve(path);
    if (c.empty()) return false;
    if (!isInside(c, g.folder)) {
        noteRefusal(g, path);
        return false;
    }
    std::error_code ec;
    return fs::is_regular_file(c, ec);
}

std::string guardedExpandPath(const std::string& path, void*)
{
    return path;
}

bool guardedReadFile(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user)
{
    auto& g = *static_cast<FsGuard*>(user);
    fs::path c = resolve(path);
    if (c.empty() || !isInside(c, g.folder)) {
        noteRefusal(g, path);
        if (err) *err += path + " is outside the scene folder";
        return false;
    }
    std::ifstream in(c, std::ios::binary);
    if (!in) {
        if (err) *err += "cannot open " + path;
        return false;
    }
    out->assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    return true;
}

// Image pixels are never used: accept whatever is there so textures cannot fail a load.
bool ignoreImage(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*)
{
    return true;
}

// ---- small helpers ----

// Instancing is flattened, so a tiny file can ask for any amount of geometry; this caps
// it far above any benchmark scene (about 3 GB of positions) but below 32-bit indices.
constexpr size_t kMaxVertices = size_t(1) << 28;

bool finite3(const glm::dvec3& v)
{
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

bool extNumber(const tinygltf::ExtensionMap& ext, const char* name, const char* key, float& out)
{
    auto it = ext.find(name);
    if (it == ext.end() || !it->second.Has(key)) return false;
    const tinygltf::Value& v = it->second.Get(key);
    if (!v.IsNumber() || !std::isfinite(v.GetNumberAsDouble())) return false;
    out = float(v.GetNumberAsDouble());
    return true;
}

Material gltfDefaultMaterial()
{
    Material m;
    m.name = "default";
    m.baseColor = glm::vec3(1.0f);
    m.metallic = 1.0f;
    m.roughness = 1.0f;
    return m;
}

// ---- the conversion ----

class Builder {
public:
    Builder(const std::string& path, const tinygltf::Model& model, const LoadOptions& opt)
        : m_path(path), m_model(model), m_opt(opt), m_lightUsed(model.lights.size(), false)
    {
    }

    Scene build()
    {
        m_scene.name = fs::path(m_path).stem().string();
        checkExtensions();
        convertMaterials();
        walk();
        finishNormals();
        finishCameras();
        for (size_t i = 0; i < m_lightUsed.size(); ++i)
            if (!m_lightUsed[i])
                warn("light " + std::to_string(i) + " '" + m_model.lights[i].name +
                     "' is not attached to any node of the scene; ignored");
        if (m_scene.materials.empty()) m_scene.materials.push_back(gltfDefaultMaterial());
        m_scene.validate(m_path);
        return std::move(m_scene);
    }

private:
    struct View {
        const unsigned char* data = nullptr;
        size_t stride = 0;
        size_t count = 0;
    };

    [[noreturn]] void fail(const std::string& msg) const { throw InputError(m_path + ": " + msg); }
    [[noreturn]] void missing(const std::string& what, const char* kind, long idx) const
    {
        fail(what + " uses " + kind + " " + std::to_string(idx) + ", which does not exist");
    }
    void warn(const std::string& msg) { m_scene.warnings.push_back(msg); }

    void checkExtensions()
    {
        // Each changes how geometry is stored or instanced; loading without it would be wrong.
        static const char* const unsupported[] = {"KHR_draco_mesh_compression", "EXT_meshopt_compression",
                                                  "KHR_mesh_quantization", "EXT_mesh_gpu_instancing"};
        for (const auto& e : m_model.extensionsRequired)
            for (const char* u : unsupported)
                if (e == u) fail("requires extension " + e + ", which is not supported");
    }

    void convertMaterials()
    {
        for (const auto& src : m_model.materials) {
            Material m = gltfDefaultMaterial();
            m.name = src.name;
            const auto& pbr = src.pbrMetallicRoughness;
            if (pbr.baseColorFactor.size() >= 3)
                m.baseColor =
                    glm::vec3(glm::dvec3(pbr.baseColorFactor[0], pbr.baseColorFactor[1], pbr.baseColorFactor[2]));
            if (pbr.baseColorFactor.size() >= 4) m.alpha = float(pbr.baseColorFactor[3]);
            m.metallic = float(pbr.metallicFactor);
            m.roughness = float(pbr.roughnessFactor);
            if (src.emissiveFactor.size() >= 3)
                m.emissive = glm::vec3(glm::dvec3(src.emissiveFactor[0], src.emissiveFactor[1], src.emissiveFactor[2]));
            m.doubleSided = src.doubleSided;
            extNumber(src.extensions, "KHR_materials_emissive_strength", "emissiveStrength", m.emissiveStrength);
            extNumber(src.extensions, "KHR_materials_transmission", "transmissionFactor", m.transmission);
            extNumber(src.extensions, "KHR_materials_ior", "ior", m.ior);
            extNumber(src.extensions, "KHR_materials_specular", "specularFactor", m.specular);
            m_scene.materials.push_back(m);
        }
    }

    uint32_t defaultMaterial()
    {
        if (m_defaultMaterial < 0) {
            m_defaultMaterial = int(m_scene.materials.size());
            m_scene.materials.push_back(gltfDefaultMaterial());
        }
        return uint32_t(m_defaultMaterial);
    }

    std::vector<int> roots() const
    {
        if (!m_model.scenes.empty()) {
            int s = m_model.defaultScene < 0 ? 0 : m_model.defaultScene;
            if (size_t(s) >= m_model.scenes.size()) fail("default scene " + std::to_string(s) + " does not exist");
            return m_model.scenes[size_t(s)].nodes;
        }
        std::vector<bool> isChild(m_model.nodes.size(), false);
        for (const auto& n : m_model.nodes)
            for (int c : n.children)
                if (c >= 0 && size_t(c) < isChild.size()) isChild[size_t(c)] = true;
        std::vector<int> r;
        for (size_t i = 0; i < isChild.size(); ++i)
            if (!isChild[i]) r.push_back(int(i));
        return r;
    }

    // Depth-first pre-order with an explicit stack: a deep hierarchy must not blow the
    // call stack, and a node reached twice (cycle or two parents) is refused.
    void walk()
    {
        struct Item {
            int node;
            glm::dmat4 parent;
        };
        std::vector<Item> stack;
        std::vector<bool> seen(m_model.nodes.size(), false);
        std::vector<int> r = roots();
        for (auto it = r.rbegin(); it != r.rend(); ++it) stack.push_back({*it, glm::dmat4(1.0)});
        while (!stack.empty()) {
            Item item = stack.back();
            stack.pop_back();
            if (item.node < 0 || size_t(item.node) >= m_model.nodes.size())
                fail("node index " + std::to_string(item.node) + " does not exist");
            if (seen[size_t(item.node)])
                fail("node " + std::to_string(item.node) + " is reached twice in the scene " +
                     "hierarchy (a cycle, or a node with two parents)");
            seen[size_t(item.node)] = true;
            const tinygltf::Node& node = m_model.nodes[size_t(item.node)];
            glm::dmat4 world = item.parent * localMatrix(item.node, node);
            visitNode(item.node, node, world);
            for (auto it = node.children.rbegin(); it != node.children.rend(); ++it) stack.push_back({*it, world});
        }
    }

    glm::dmat4 localMatrix(int idx, const tinygltf::Node& node) const
    {
        const std::string what = "node " + std::to_string(idx) + " '" + node.name + "'";
        auto checkLen = [&](const std::vector<double>& v, size_t n, const char* field) {
            if (!v.empty() && v.size() != n)
                fail(what + " has a " + field + " of " + std::to_string(v.size()) + " numbers, expected " +
                     std::to_string(n));
            for (double d : v)
                if (!std::isfinite(d)) fail(what + " has a non-finite " + field);
        };
        checkLen(node.matrix, 16, "matrix");
        checkLen(node.translation, 3, "translation");
        checkLen(node.rotation, 4, "rotation");
        checkLen(node.scale, 3, "scale");
        glm::dmat4 m(1.0);
        if (!node.matrix.empty()) { // column-major, as in glm
            for (int c = 0; c < 4; ++c)
                for (int r = 0; r < 4; ++r) m[c][r] = node.matrix[size_t(c * 4 + r)];
            return m;
        }
        if (!node.translation.empty())
            m[3] = glm::dvec4(node.translation[0], node.translation[1], node.translation[2], 1.0);
        if (!node.rotation.empty()) {
            const auto& q = node.rotation; // x, y, z, w
            double len = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
            if (!(len > 1e-12)) fail(what + " has a zero rotation quaternion");
            m = m * glm::mat4_cast(glm::dquat(q[3] / len, q[0] / len, q[1] / len, q[2] / len));
        }
        if (!node.scale.empty())
            m = m * glm::dmat4(glm::dvec4(node.scale[0], 0, 0, 0), glm::dvec4(0, node.scale[1], 0, 0),
                               glm::dvec4(0, 0, node.scale[2], 0), glm::dvec4(0, 0, 0, 1));
        return m;
    }

    void visitNode(int idx, const tinygltf::Node& node, const glm::dmat4& world)
    {
        const std::string what = "node " + std::to_string(idx) + " '" + node.name + "'";
        if (node.mesh >= 0) {
            if (size_t(node.mesh) >= m_model.meshes.size()) missing(what, "mesh", node.mesh);
            const auto& mesh = m_model.meshes[size_t(node.mesh)];
            for (size_t p = 0; p < mesh.primitives.size(); ++p) emitPrimitive(node.mesh, p, world);
        }
        if (node.camera >= 0) {
            if (size_t(node.camera) >= m_model.cameras.size()) missing(what, "camera", node.camera);
            emitCamera(m_model.cameras[size_t(node.camera)], node, world);
        }
        auto ext = node.extensions.find("KHR_lights_punctual");
        if (ext != node.extensions.end() && ext->second.Has("light")) {
            const tinygltf::Value& v = ext->second.Get("light");
            int li = v.IsNumber() ? v.GetNumberAsInt() : -1;
            if (li < 0 || size_t(li) >= m_model.lights.size()) missing(what, "light", li);
            m_lightUsed[size_t(li)] = true;
            emitLight(m_model.lights[size_t(li)], world);
        }
    }

    const tinygltf::Accessor& accessor(int idx, const std::string& what) const
    {
        if (idx < 0 || size_t(idx) >= m_model.accessors.size()) missing(what, "accessor", idx);
        return m_model.accessors[size_t(idx)];
    }

    // Resolves an accessor to memory, checking every offset against the real buffer.
    View view(int accIdx, const std::string& what, size_t elem) const
    {
        const auto& acc = accessor(accIdx, what);
        if (acc.sparse.isSparse) fail(what + ": sparse accessors are not supported");
        View v;
        v.count = acc.count;
        v.stride = elem;
        // Without sparse data such an accessor is all zeros: useless, and its count would
        // be the only bound on the memory we allocate.
        if (acc.bufferView < 0) fail(what + ": accessors without a bufferView are not supported");
        if (size_t(acc.bufferView) >= m_model.bufferViews.size()) missing(what, "bufferView", acc.bufferView);
        const auto& bv = m_model.bufferViews[size_t(acc.bufferView)];
        if (bv.buffer < 0 || size_t(bv.buffer) >= m_model.buffers.size())
            missing(what + ": bufferView " + std::to_string(acc.bufferView), "buffer", bv.buffer);
        const auto& buf = m_model.buffers[size_t(bv.buffer)].data;
        if (bv.byteOffset > buf.size() || bv.byteLength > buf.size() - bv.byteOffset)
            fail(what + ": bufferView " + std::to_string(acc.bufferView) + " (offset " + std::to_string(bv.byteOffset) +
                 ", length " + std::to_string(bv.byteLength) + ") is outside its buffer of " +
                 std::to_string(buf.size()) + " bytes");
        if (bv.byteStride != 0) {
            if (bv.byteStride < elem) fail(what + ": byteStride is smaller than one element");
            v.stride = bv.byteStride;
        }
        if (v.count > 0) {
            // Last byte read = byteOffset + stride*(count-1) + elem, computed without overflow.
            const size_t len = bv.byteLength;
            bool ok = acc.byteOffset <= len && elem <= len - acc.byteOffset &&
                      (v.count - 1) <= (len - acc.byteOffset - elem) / v.stride;
            if (!ok)
                fail(what + ": accessor " + std::to_string(accIdx) + " (offset " + std::to_string(acc.byteOffset) +
                     ", " + std::to_string(v.count) + " elements, stride " + std::to_string(v.stride) +
                     ") reads beyond the end of bufferView " + std::to_string(acc.bufferView) + " (" +
                     std::to_string(len) + " bytes)");
        }
        v.data = buf.data() + bv.byteOffset + acc.byteOffset;
        return v;
    }

    std::vector<glm::dvec3> readVec3(int accIdx, const std::string& what) const
    {
        const auto& acc = accessor(accIdx, what);
        if (acc.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT || acc.type != TINYGLTF_TYPE_VEC3)
            fail(what + " must be float VEC3 (component type " + std::to_string(acc.componentType) + ", type " +
                 std::to_string(acc.type) + ")");
        View v = view(accIdx, what, 3 * sizeof(float));
        std::vector<glm::dvec3> out(v.count);
        for (size_t i = 0; i < v.count; ++i) {
            float f[3];
            std::memcpy(f, v.data + i * v.stride, sizeof f);
            out[i] = glm::dvec3(f[0], f[1], f[2]);
            if (!finite3(out[i])) fail(what + " value " + std::to_string(i) + " is not finite (NaN or Inf)");
        }
        return out;
    }

    std::vector<uint32_t> readIndices(int accIdx, const std::string& what) const
    {
        const auto& acc = accessor(accIdx, what);
        const int ct = acc.componentType;
        const size_t cs = ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE    ? 1
                          : ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ? 2
                          : ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT   ? 4
                                                                         : 0;
        if (cs == 0 || acc.type != TINYGLTF_TYPE_SCALAR)
            fail(what + " must be SCALAR UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT " + "(component type " +
                 std::to_string(ct) + ", type " + std::to_string(acc.type) + ")");
        View v = view(accIdx, what, cs);
        std::vector<uint32_t> out(v.count);
        for (size_t i = 0; i < v.count; ++i) {
            const unsigned char* p = v.data + i * v.stride;
            if (cs == 1) {
                out[i] = *p;
            } else if (cs == 2) {
                uint16_t s;
                std::memcpy(&s, p, 2);
                out[i] = s;
            } else {
                std::memcpy(&out[i], p, 4);
            }
        }
        return out;
    }

    void emitPrimitive(int meshIdx, size_t primIdx, const glm::dmat4& world)
    {
        const auto& mesh = m_model.meshes[size_t(meshIdx)];
        const auto& prim = mesh.primitives[primIdx];
        const std::string what =
            "mesh " + std::to_string(meshIdx) + " '" + mesh.name + "' primitive " + std::to_string(primIdx);
        const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
        if (mode >= TINYGLTF_MODE_POINTS && mode <= TINYGLTF_MODE_LINE_STRIP) {
            static const char* const names[] = {"POINTS", "LINES", "LINE_LOOP", "LINE_STRIP"};
            warn(what + " has mode " + names[mode] + "; skipped (only triangles are loaded)");
            return;
        }
        if (mode > TINYGLTF_MODE_TRIANGLE_FAN) fail(what + " has unknown mode " + std::to_string(mode));
        if (prim.extensions.count("KHR_draco_mesh_compression"))
            fail(what + " is Draco-compressed, which is not supported");
        auto posIt = prim.attributes.find("POSITION");
        if (posIt == prim.attributes.end()) fail(what + " has no POSITION attribute");
        std::vector<glm::dvec3> pos = readVec3(posIt->second, what + " POSITION");
        std::vector<glm::dvec3> nrm;
        auto nIt = prim.attributes.find("NORMAL");
        if (nIt != prim.attributes.end()) {
            nrm = readVec3(nIt->second, what + " NORMAL");
            if (nrm.size() != pos.size())
                fail(what + " has " + std::to_string(nrm.size()) + " normals for " + std::to_string(pos.size()) +
                     " positions");
        }
        std::vector<uint32_t> idx;
        if (prim.indices >= 0) {
            idx = readIndices(prim.indices, what + " indices");
            for (uint32_t i : idx)
                if (i >= pos.size())
                    fail(what + " index " + std::to_string(i) + " is out of range (vertex count " +
                         std::to_string(pos.size()) + ")");
        } else {
            idx.resize(pos.size());
            for (size_t i = 0; i < idx.size(); ++i) idx[i] = uint32_t(i);
        }
        if (!prim.targets.empty()) warn(what + " has morph targets; the base shape is used");

        uint32_t mat;
        if (prim.material >= 0) {
            if (size_t(prim.material) >= m_model.materials.size()) missing(what, "material", prim.material);
            mat = uint32_t(prim.material);
        } else {
            mat = defaultMaterial();
        }

        const size_t n = idx.size();
        const size_t nTris = mode == TINYGLTF_MODE_TRIANGLES ? n / 3 : (n >= 3 ? n - 2 : 0);
        const size_t base = m_scene.positions.size();
        if (pos.size() > kMaxVertices - base || nTris > kMaxVertices - m_scene.triangles.size())
            fail(what + " makes the scene exceed " + std::to_string(kMaxVertices) +
                 " vertices or triangles (instancing is flattened)");
        const glm::dmat3 lin(world);
        const double det = glm::determinant(lin);
        // Cofactor matrix = det * inverse-transpose; well defined even when det == 0.
        const glm::dmat3 cof(glm::cross(lin[1], lin[2]), glm::cross(lin[2], lin[0]), glm::cross(lin[0], lin[1]));
        const double nSign = det < 0.0 ? -1.0 : 1.0;
        for (size_t i = 0; i < pos.size(); ++i) {
            glm::vec3 p(glm::dvec3(world * glm::dvec4(pos[i], 1.0)));
            if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
                fail(what + " vertex " + std::to_string(i) + " is not finite after the node transform");
            m_scene.positions.push_back(p);
            glm::dvec3 wn(0.0);
            if (!nrm.empty()) {
                wn = nSign * (cof * nrm[i]);
                double len = glm::length(wn);
                wn = len > 0.0 && std::isfinite(len) ? wn / len : glm::dvec3(0.0);
            }
            m_scene.normals.push_back(glm::vec3(wn));
        }
        (nrm.empty() ? m_primsWithoutNormals : m_primsWithNormals)++;

        auto emit = [&](uint32_t a, uint32_t b, uint32_t c) {
            if (det < 0.0) std::swap(b, c); // mirrored: keep counter-clockwise fronts
            const auto o = uint32_t(base);
            m_scene.triangles.emplace_back(o + a, o + b, o + c);
            m_scene.triMaterial.push_back(mat);
        };
        if (mode == TINYGLTF_MODE_TRIANGLES) {
            if (n % 3 != 0)
                warn(what + " has " + std::to_string(n) +
                     " indices, not a multiple of 3; the partial triangle is dropped");
            for (size_t t = 0; t + 2 < n; t += 3) emit(idx[t], idx[t + 1], idx[t + 2]);
        } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
            for (size_t t = 0; t + 2 < n; ++t) // spec: {v_i, v_{i+1+i%2}, v_{i+2-i%2}}
                emit(idx[t], idx[t + 1 + t % 2], idx[t + 2 - t % 2]);
        } else { // fan, spec: {v_{i+1}, v_{i+2}, v_0}
            for (size_t t = 0; t + 2 < n; ++t) emit(idx[t + 1], idx[t + 2], idx[0]);
        }
    }

    // A node axis in world space, unit; zero when the transform collapses it.
    glm::dvec3 nodeAxis(const glm::dmat4& world, const glm::dvec3& axis) const
    {
        glm::dvec3 d = glm::dmat3(world) * axis;
        double len = glm::length(d);
        return len > 1e-300 && std::isfinite(len) ? d / len : glm::dvec3(0.0);
    }

    void emitCamera(const tinygltf::Camera& cam, const tinygltf::Node& node, const glm::dmat4& world)
    {
        const std::string name = cam.name.empty() ? node.name : cam.name;
        if (cam.type != "perspective") {
            warn("camera '" + name + "' is " + cam.type + "; only perspective cameras are loaded");
            return;
        }
        Camera c;
        c.name = name;
        c.eye = glm::vec3(glm::dvec3(world[3]));
        glm::dvec3 fwd = nodeAxis(world, glm::dvec3(0, 0, -1));
        glm::dvec3 up = nodeAxis(world, glm::dvec3(0, 1, 0));
        up -= glm::dot(up, fwd) * fwd;
        if (glm::length(fwd) == 0.0 || !(glm::length(up) > 1e-9) || !finite3(glm::dvec3(world[3])))
            fail("camera '" + name + "': its node transform is degenerate");
        c.forward = glm::vec3(fwd);
        c.up = glm::vec3(glm::normalize(up));
        if (!(cam.perspective.yfov > 0.0 && cam.perspective.yfov < 3.14159))
            fail("camera '" + name + "' has yfov " + std::to_string(cam.perspective.yfov));
        c.yfov = float(cam.perspective.yfov);
        c.aspect = cam.perspective.aspectRatio > 0.0 ? float(cam.perspective.aspectRatio) : 0.0f;
        m_scene.cameras.push_back(c);
        m_cameraNodeNames.push_back(node.name);
    }

    void emitLight(const tinygltf::Light& src, const glm::dmat4& world)
    {
        Light l;
        l.name = src.name;
        if (src.type == "point")
            l.type = LightType::Point;
        else if (src.type == "spot")
            l.type = LightType::Spot;
        else if (src.type == "directional")
            l.type = LightType::Directional;
        else {
            warn("light '" + src.name + "' has unknown type '" + src.type + "'; ignored");
            return;
        }
        if (!finite3(glm::dvec3(world[3]))) fail("light '" + src.name + "': its node transform is not finite");
        l.position = glm::vec3(glm::dvec3(world[3]));
        glm::dvec3 dir = nodeAxis(world, glm::dvec3(0, 0, -1));
        if (glm::length(dir) > 0.0)
            l.direction = glm::vec3(dir);
        else if (l.type != LightType::Point)
            fail("light '" + src.name + "': its node transform has no direction");
        if (src.color.size() >= 3) l.color = glm::vec3(glm::dvec3(src.color[0], src.color[1], src.color[2]));
        l.intensity = float(src.intensity);
        l.range = float(src.range);
        l.innerCone = float(src.spot.innerConeAngle);
        l.outerCone = float(src.spot.outerConeAngle);
        m_scene.lights.push_back(l);
    }

    void finishNormals()
    {
        if (m_primsWithoutNormals == 0) return;
        if (m_primsWithNormals > 0)
            warn(std::to_string(m_primsWithoutNormals) + " of " +
                 std::to_string(m_primsWithNormals + m_primsWithoutNormals) +
                 " primitives have no NORMAL; normals dropped for the whole scene");
        m_scene.normals.clear();
    }

    void finishCameras()
    {
        if (m_opt.cameraName.empty()) return;
        auto& cams = m_scene.cameras;
        for (size_t i = 0; i < cams.size(); ++i)
            if (cams[i].name == m_opt.cameraName || m_cameraNodeNames[i] == m_opt.cameraName) {
                std::rotate(cams.begin(), cams.begin() + long(i), cams.begin() + long(i) + 1);
                return;
            }
        std::string names;
        for (const auto& c : cams) names += (names.empty() ? "'" : ", '") + c.name + "'";
        fail("no camera named '" + m_opt.cameraName + "' (cameras: " + (names.empty() ? "none" : names) + ")");
    }

    const std::string& m_path;
    const tinygltf::Model& m_model;
    const LoadOptions& m_opt;
    Scene m_scene;
    std::vector<bool> m_lightUsed;
    std::vector<std::string> m_cameraNodeNames; // parallel to m_scene.cameras
    int m_defaultMaterial = -1;
    size_t m_primsWithNormals = 0;
    size_t m_primsWithoutNormals = 0;
};

std::string lower(std::string s)
{
    for (auto& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

} // namespace

Scene loadGltf(const std::string& path, const LoadOptions& opt)
{
    const std::string ext = lower(fs::path(path).extension().string());
    if (ext != ".gltf" && ext != ".glb")
        throw InputError(path + ": not a glTF file (expected extension .gltf or .glb)");
    std::error_code ec;
    if (!fs::exists(path, ec)) throw InputError(path + ": file not found");
    if (!fs::is_regular_file(path, ec)) throw InputError(path + ": not a regular file");
    if (fs::file_size(path, ec) == 0 || ec) throw InputError(path + ": file is empty or unreadable");

    FsGuard guard;
    const fs::path canon = resolve(path);
    if (canon.empty()) throw InputError(path + ": cannot resolve the path");
    guard.folder = canon.parent_path();
    guard.baseDir = guard.folder.string();

    tinygltf::TinyGLTF gltf;
    gltf.SetFsCallbacks({&guardedFileExists, &guardedExpandPath, &guardedReadFile, nullptr, &guard});
    gltf.SetImageLoader(&ignoreImage, nullptr);

    tinygltf::Model model;
    std::string err, warnings;
    bool ok = false;
    try {
        ok = ext == ".glb" ? gltf.LoadBinaryFromFile(&model, &err, &warnings, canon.string())
                           : gltf.LoadASCIIFromFile(&model, &err, &warnings, canon.string());
    } catch (const std::exception& e) {
        throw InputError(path + ": malformed glTF file: " + e.what());
    }
    // Checked first: a refused buffer also fails the load, with a vaguer tinygltf message.
    if (!guard.refused.empty())
        throw InputError(path + ": URI '" + guard.refused.front() + "' resolves outside the scene folder; refused");
    if (!ok) {
        while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
        throw InputError(path + ": malformed or truncated glTF file: " + (err.empty() ? "unknown error" : err));
    }
    try {
        Scene scene = Builder(path, model, opt).build();
        std::istringstream lines(warnings);
        for (std::string line; std::getline(lines, line);)
            if (!line.empty()) scene.warnings.push_back("tinygltf: " + line);
        return scene;
    } catch (const InputError&) {
        throw;
    } catch (const std::exception& e) {
        throw InputError(path + ": cannot convert the glTF file: " + e.what());
    }
}

} // namespace grug
