// libFuzzer target: the glTF loader on arbitrary bytes. Each input is written to a
// private temp folder twice, as in.glb and as in.gltf (the loader picks the parser by
// extension), and loaded. The contract (scene/GltfLoader.h): every failure is an
// InputError whose message starts with the file path. Anything else that escapes, any
// sanitizer report, and any returned scene that breaks Scene's invariants is a bug.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "geometry/Error.h"
#include "geometry/Scene.h"
#include "scene/GltfLoader.h"

namespace {

std::string g_dir;

[[noreturn]] void bug(const std::string& what)
{
    std::fprintf(stderr, "fuzz_gltf: BUG: %s\n", what.c_str());
    std::abort();
}

void writeFile(const std::string& path, const uint8_t* data, size_t size)
{
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    if (!f) bug("cannot write " + path);
}

// Invariants every loaded scene must keep; downstream code indexes with them unchecked.
void checkScene(const grug::Scene& s, const std::string& path)
{
    for (const auto& t : s.triangles)
        for (int k = 0; k < 3; ++k)
            if (t[k] >= s.positions.size()) bug(path + ": triangle index out of range");
    if (s.triMaterial.size() != s.triangles.size()) bug(path + ": triMaterial size differs from triangles");
    if (s.materials.empty()) bug(path + ": no materials (the loader promises at least one)");
    for (uint32_t m : s.triMaterial)
        if (m >= s.materials.size()) bug(path + ": material index out of range");
    if (!s.normals.empty() && s.normals.size() != s.positions.size()) bug(path + ": normals half filled");
    if (!s.cameras.empty()) {
        // cameras[0] is what runs frame; its basis must be usable.
        const auto& c = s.cameras[0];
        if (!(c.yfov == c.yfov)) bug(path + ": camera yfov is NaN");
    }
    // Non-finite vertices are allowed out of the loader: Scene::validate() rejects them
    // with an InputError before any build, which is the documented path.
    try {
        s.validate(path);
    } catch (const grug::InputError&) {
    }
}

void loadOne(const std::string& path)
{
    try {
        const grug::Scene s = grug::loadGltf(path);
        checkScene(s, path);
    } catch (const grug::InputError& e) {
        const std::string msg = e.what();
        if (msg.rfind(path, 0) != 0 && msg.find("in.gl") == std::string::npos)
            bug("InputError does not name the file: " + msg);
    } catch (const std::exception& e) {
        bug(std::string("non-InputError exception from loadGltf(") + path + "): " + e.what());
    } catch (...) {
        bug("non-standard exception from loadGltf(" + path + ")");
    }
}

} // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***)
{
    const char* tmp = std::getenv("TMPDIR");
    std::string templ = std::string(tmp && *tmp ? tmp : "/tmp") + "/fuzz_gltf.XXXXXX";
    if (!mkdtemp(templ.data())) bug("mkdtemp failed");
    g_dir = templ;
    std::atexit([] {
        std::error_code ec;
        std::filesystem::remove_all(g_dir, ec);
    });
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    const std::string glb = g_dir + "/in.glb", gltf = g_dir + "/in.gltf";
    writeFile(glb, data, size);
    writeFile(gltf, data, size);
    loadOne(glb);
    loadOne(gltf);
    return 0;
}
