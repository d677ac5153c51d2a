// Wall time of each phase of making a memory image, for docs/PERFORMANCE.md:
//   image_phases SCENE [GRID_LOG2 [THREADS]]
// scene load, scene content hash, kd build, GrUG build, whole image build, image content
// hash, save, load. Nothing is asserted; the figures go to stdout.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numeric>
#include <string>
#include <unistd.h>

#include "SceneSource.h"
#include "image/ImageBuilder.h"

using namespace grug;

namespace {
double since(std::chrono::steady_clock::time_point t0)
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
} // namespace

int main(int argc, char** argv)
{
    if (argc < 2) {
        std::fprintf(stderr, "usage: image_phases SCENE [GRID_LOG2 [THREADS]]\n");
        return 2;
    }
    const int log2 = argc > 2 ? std::atoi(argv[2]) : 9;
    if (argc > 3) ::setenv("GRUG_BUILD_THREADS", argv[3], 1);
    auto t = std::chrono::steady_clock::now();
    const Scene scene = loadSceneSpec(argv[1]);
    std::printf("scene load          %8.3f s  (%zu triangles)\n", since(t), scene.triangles.size());
    t = std::chrono::steady_clock::now();
    const uint64_t sh = scene.contentHash();
    std::printf("scene content hash  %8.3f s  (%016llx)\n", since(t), (unsigned long long)sh);

    ImageBuildParams p;
    p.grug.log2Cells = log2;
    t = std::chrono::steady_clock::now();
    {
        std::vector<uint32_t> prims(scene.triangles.size());
        std::iota(prims.begin(), prims.end(), 0u);
        const KdTree tree = buildKdTree(scene, prims, toDouble(scene.bounds()), p.kd);
        std::printf("kd build            %8.3f s  (%zu nodes)\n", since(t), tree.nodes.size());
    }
    t = std::chrono::steady_clock::now();
    {
        const GrugForest f = buildGrug(scene, p.grug);
        std::printf("grug build          %8.3f s  (%zu groups)\n", since(t), f.records.size());
    }
    t = std::chrono::steady_clock::now();
    const MemoryImage img = buildImage(scene, p);
    std::printf("image build         %8.3f s\n", since(t));
    t = std::chrono::steady_clock::now();
    const uint64_t ch = img.contentHash();
    std::printf("image content hash  %8.3f s  (%016llx)\n", since(t), (unsigned long long)ch);
    const std::string path =
        std::filesystem::temp_directory_path().string() + "/image_phases." + std::to_string(::getpid()) + ".grugimg";
    t = std::chrono::steady_clock::now();
    img.save(path);
    std::printf("save                %8.3f s  (%llu bytes)\n", since(t),
                (unsigned long long)std::filesystem::file_size(path));
    t = std::chrono::steady_clock::now();
    {
        const MemoryImage back = MemoryImage::load(path);
        std::printf("load                %8.3f s\n", since(t));
        t = std::chrono::steady_clock::now();
        const nlohmann::json d = back.describe();
        std::printf("describe (loaded)   %8.3f s  (%s)\n", since(t), d["content_hash"].get<std::string>().c_str());
    }
    std::filesystem::remove(path);
    return 0;
}
