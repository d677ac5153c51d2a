#include "TestSupport.h"

#include <cstdlib>
#include <filesystem>
#include <vector>

#include "accel/GrugBuilder.h"

namespace fs = std::filesystem;

namespace grug::test {

std::string sourceDir()
{
    if (const char* env = std::getenv("GRUG_SOURCE_DIR"); env && *env) return env;
    return GRUG_SOURCE_TREE;
}

std::string sharedScenesDir()
{
    if (const char* env = std::getenv("GRUG_SCENES_DIR"); env && *env)
        return fs::is_directory(env) ? std::string(env) : std::string();
    const std::string dir = GRUG_SCENES_DIR;
    return fs::is_directory(dir) ? fs::canonical(dir).string() : std::string();
}

bool ciMode()
{
    const char* ci = std::getenv("CI");
    return ci && std::string(ci) == "true";
}

std::string makeTempDir(const std::string& tag)
{
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = tag;
    if (info) name += std::string("_") + info->test_suite_name() + "_" + info->name();
    for (auto& c : name)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    fs::path p = fs::current_path() / "tmp" / name;
    fs::remove_all(p);
    fs::create_directories(p);
    return p.string();
}

void expectForestTilesGrid(const GrugForest& f)
{
    const GridSpace& g = f.grid;
    ASSERT_EQ(f.table.size(), g.cellCount());
    std::vector<uint64_t> cellsPerRecord(f.records.size(), 0);
    for (uint32_t x = 0; x < g.cells[0]; ++x)
        for (uint32_t y = 0; y < g.cells[1]; ++y)
            for (uint32_t z = 0; z < g.cells[2]; ++z) {
                const uint32_t r = f.table[g.hash(x, y, z)];
                ASSERT_LT(r, f.records.size());
                const GroupRecord& rec = f.records[r];
                const uint32_t c[3] = {x, y, z};
                for (int a = 0; a < 3; ++a) {
                    ASSERT_GE(c[a], rec.lo[a]) << "the cell's group must contain it";
                    ASSERT_LE(c[a], rec.hi[a]);
                    ASSERT_LT(uint32_t(rec.hi[a]), g.cells[a]) << "groups end at n_a";
                }
                ++cellsPerRecord[r];
            }
    for (size_t r = 0; r < f.records.size(); ++r) {
        const GroupRecord& rec = f.records[r];
        const uint64_t volume = uint64_t(rec.hi[0] - rec.lo[0] + 1) * uint64_t(rec.hi[1] - rec.lo[1] + 1) *
                                uint64_t(rec.hi[2] - rec.lo[2] + 1);
        EXPECT_EQ(cellsPerRecord[r], volume) << "record " << r;
    }
}

} // namespace grug::test
