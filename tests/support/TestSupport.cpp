#include "TestSupport.h"

#include <cstdlib>
#include <filesystem>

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

} // namespace grug::test
