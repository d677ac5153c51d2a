// Helpers shared by the tests: the shared benchmark scenes, temp dirs.
#pragma once

#include <string>

#include <gtest/gtest.h>

namespace grug {
struct GrugForest;
}

namespace grug::test {

// The GrUG forest tiles its grid: every cell's table entry names a group whose box
// contains the cell and ends inside the grid (per axis n_a: pow2 or fitted), and each
// group's box is covered exactly by the cells that point to it (so the groups are
// disjoint and tile the grid). gtest expectations.
void expectForestTilesGrid(const GrugForest& f);

// Folder of the shared benchmark scenes, or "" when it is absent.
std::string sharedScenesDir();
bool ciMode(); // CI=true in the environment: missing shared scenes are failures

// The repository's source tree: $GRUG_SOURCE_DIR, else the tree this library was
// configured from (an absolute path compiled in; __FILE__ may be relative, e.g. under
// ccache with a base_dir).
std::string sourceDir();

// A fresh, empty directory under the test's working directory.
std::string makeTempDir(const std::string& tag);

} // namespace grug::test

// Sets `var` to the path of a shared scene, or skips the test (fails it under CI=true).
#define GRUG_REQUIRE_SHARED_SCENE(var, file)                                                                           \
    std::string var;                                                                                                   \
    do {                                                                                                               \
        std::string dir_ = ::grug::test::sharedScenesDir();                                                            \
        if (dir_.empty()) {                                                                                            \
            if (::grug::test::ciMode()) FAIL() << "CI=true but the shared scenes folder is missing; it must be there"; \
            GTEST_SKIP() << "shared scenes folder not found; skipping " << file;                                       \
        }                                                                                                              \
        var = dir_ + "/" + file;                                                                                       \
    } while (0)
