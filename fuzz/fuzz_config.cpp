// libFuzzer target: the TOML config and sweep-spec path on arbitrary bytes. Each input
// is written to a private temp folder as in.toml and read twice:
//  * as an experiment config: Config::load, Params::fromConfig, checkAllRead, then the
//    resolved TOML is loaded again and must give the same text (configs/README.md:
//    "loading it again gives the same parameters and the same text");
//  * as a sweep spec: SweepSpec::fromFile, then expand() when it has at most
//    kMaxExpandPoints points (a larger sweep is valid but only slow to validate).
// The contract: every input ends in success or an InputError; nothing else escapes
// (a GRUG_CHECK's std::logic_error is a broken invariant), and no sanitizer report.
// The folder also holds files an input may name: base.toml and small.toml (configs to
// include or to use as a sweep base) and d.ini (a DRAMsim3 device file for dram.import).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

#include "Config.h"
#include "Params.h"
#include "SweepSpec.h"
#include "geometry/Error.h"

namespace {

constexpr size_t kMaxExpandPoints = 64;

std::string g_dir;

[[noreturn]] void bug(const std::string& what)
{
    std::fprintf(stderr, "fuzz_config: BUG: %s\n", what.c_str());
    std::abort();
}

void writeFile(const std::string& path, const std::string& bytes)
{
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.write(bytes.data(), std::streamsize(bytes.size()));
    if (!f) bug("cannot write " + path);
}

std::string readFile(const std::string& path)
{
    std::ifstream f(path, std::ios::binary);
    if (!f) bug("cannot read " + path);
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
}

// The config path: a valid config's resolved TOML loads again to the same text.
void configPath(const std::string& path)
{
    std::string resolved;
    try {
        grug::Config c;
        c.load(path);
        (void)grug::Params::fromConfig(c);
        c.checkAllRead();
        resolved = c.resolvedToml();
        (void)c.resolvedJson();
    } catch (const grug::InputError&) {
        return;
    }
    const std::string again = g_dir + "/resolved.toml";
    writeFile(again, resolved);
    try {
        grug::Config c;
        c.load(again);
        (void)grug::Params::fromConfig(c);
        c.checkAllRead();
        if (c.resolvedToml() != resolved) bug("the resolved config does not load back to the same text:\n" + resolved);
    } catch (const grug::InputError& e) {
        bug(std::string("the resolved config of a valid config is refused: ") + e.what() + "\n" + resolved);
    }
}

void sweepPath(const std::string& path)
{
    try {
        const grug::SweepSpec s = grug::SweepSpec::fromFile(path);
        size_t points = s.combine == grug::SweepSpec::Combine::Zip ? s.axes.at(0).toml.size() : 1;
        for (const grug::SweepAxis& a : s.axes) {
            if (a.toml.empty()) bug("an axis without values");
            if (s.combine == grug::SweepSpec::Combine::Product)
                points = points > kMaxExpandPoints ? points : points * a.toml.size();
        }
        if (points <= kMaxExpandPoints) (void)s.expand();
    } catch (const grug::InputError&) {
    }
}

void copyInto(const char* from, const std::string& name)
{
    writeFile(g_dir + "/" + name, readFile(std::string(GRUG_ROOT) + "/" + from));
}

} // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***)
{
    const char* tmp = std::getenv("TMPDIR");
    std::string templ = std::string(tmp && *tmp ? tmp : "/tmp") + "/fuzz_config.XXXXXX";
    if (!mkdtemp(templ.data())) bug("mkdtemp failed");
    g_dir = templ;
    copyInto("configs/base.toml", "base.toml");
    copyInto("configs/dram/ddr4-2400-x16.ini", "d.ini");
    writeFile(g_dir + "/small.toml", "[workload]\nwidth = 8\nheight = 8\n[core]\ncount = 2\n");
    std::atexit([] {
        std::error_code ec;
        std::filesystem::remove_all(g_dir, ec);
    });
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    const std::string path = g_dir + "/in.toml";
    writeFile(path, std::string(reinterpret_cast<const char*>(data), size));
    try {
        configPath(path);
        sweepPath(path);
    } catch (const std::exception& e) {
        bug(std::string("non-InputError exception: ") + e.what());
    } catch (...) {
        bug("non-standard exception");
    }
    return 0;
}
