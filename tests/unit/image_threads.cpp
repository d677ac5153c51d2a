// The image build uses threads (kd and GrUG side by side, GrUG groups in parallel, the
// hash table in slabs); its bytes must not depend on how many. And they must not have
// changed from the serial builder this replaced: the pinned content hashes are what
// grugsim at commit 4c06b8a (serial GrUG build) reported for these scenes.
#include <cstring>
#include <string>

#include <gtest/gtest.h>

#include "geometry/Hash.h"
#include "image/ImageBuilder.h"
#include "procedural/Procedural.h"

using namespace grug;

namespace {

struct Case {
    const char* scene;
    int log2Cells;
    Threshold threshold;
    uint32_t thresholdValue;
    const char* contentHash; // from the serial builder
};

ImageBuildParams paramsOf(const Case& c, int threads)
{
    ImageBuildParams p;
    p.grug.log2Cells = c.log2Cells;
    p.grug.threshold = c.threshold;
    p.grug.thresholdValue = c.thresholdValue;
    p.threads = threads;
    return p;
}

void expectSameBytes(const MemoryImage& a, const MemoryImage& b, const std::string& what)
{
    EXPECT_EQ(0, std::memcmp(&a.constants, &b.constants, sizeof(ImageConstants))) << what;
    EXPECT_EQ(a.manifest, b.manifest) << what;
    for (int r = 0; r < kRegionCount; ++r) {
        const Region reg = Region(r);
        ASSERT_EQ(a.size(reg), b.size(reg)) << what << " " << regionName(reg);
        ASSERT_EQ(a.base(reg), b.base(reg)) << what << " " << regionName(reg);
        if (a.size(reg) == 0) continue;
        EXPECT_EQ(0, std::memcmp(a.at(reg, a.base(reg), 1), b.at(reg, b.base(reg), 1), a.size(reg)))
            << what << " " << regionName(reg);
    }
    EXPECT_EQ(a.checksum(), b.checksum()) << what;
}

} // namespace

TEST(ImageThreads, BytesAreTheSameAtAnyThreadCountAndAsTheSerialBuilder)
{
    const Case cases[] = {
        {"proc:room:20000:3", 6, Threshold::Sah, 8, "e6e46c786f7d1e35"},
        {"proc:terrain:30000:5", 7, Threshold::Sah, 8, "1f1c2b21d59a1172"},
        {"proc:forest:20000:9", 5, Threshold::Prims, 4, "117c887bd670e58c"},
    };
    for (const Case& c : cases) {
        const Scene s = makeProcedural(c.scene);
        const MemoryImage one = buildImage(s, paramsOf(c, 1));
        EXPECT_EQ(hex64(one.contentHash()), c.contentHash) << c.scene << " (1 thread)";
        for (int threads : {2, 5}) {
            const MemoryImage many = buildImage(s, paramsOf(c, threads));
            expectSameBytes(one, many, std::string(c.scene) + " at " + std::to_string(threads) + " threads");
            EXPECT_EQ(hex64(many.contentHash()), c.contentHash) << c.scene;
        }
    }
}

TEST(ImageThreads, ThreadCountComesFromGrugThreads)
{
    ::setenv("GRUG_THREADS", "3", 1);
    EXPECT_EQ(imageThreads(), 3);
    for (const char* bad : {"0", "-2", "x", "4x", "2000"}) {
        ::setenv("GRUG_THREADS", bad, 1);
        try {
            imageThreads();
            ADD_FAILURE() << "GRUG_THREADS=" << bad << " accepted";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(std::string("GRUG_THREADS=") + bad), std::string::npos) << e.what();
        }
    }
    ::unsetenv("GRUG_THREADS");
    EXPECT_GE(imageThreads(), 1);
}
