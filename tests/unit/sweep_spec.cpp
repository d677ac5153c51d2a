// Sweep specs: product and zip expansion, ranges, constraints, spec errors with
// file:line, stable point ids, and per-point validation of config values.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>

#include <gtest/gtest.h>

#include "TestSupport.h"
#include "geometry/Error.h"
#include "SweepSpec.h"

using namespace grug;
namespace fs = std::filesystem;

namespace {

// A folder holding base.toml (a tiny valid config) and the spec.
struct SpecDir {
    fs::path dir = test::makeTempDir("sweep");
    SpecDir() { std::ofstream(dir / "base.toml") << "[workload]\nwidth = 16\nheight = 16\n"; }
    std::string spec(const std::string& text, const std::string& name = "s.toml") const
    {
        std::ofstream(dir / name) << text;
        return (dir / name).string();
    }
};

std::string errorOf(const std::string& path, bool expand = false)
{
    try {
        SweepSpec s = SweepSpec::fromFile(path);
        if (expand) s.expand();
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

std::vector<std::string> axisValues(const std::vector<SweepPoint>& pts, size_t axis)
{
    std::vector<std::string> v;
    for (const auto& p : pts) v.push_back(p.axisDisplay[axis]);
    return v;
}

} // namespace

TEST(SweepSpec, ProductExpandsLastAxisFastest)
{
    SpecDir d;
    const auto pts = SweepSpec::fromFile(d.spec(R"(base = "base.toml"
[[axis]]
key = "core.count"
values = [1, 2]
[[axis]]
key = "workload.scene"
values = ["proc:room:100:1", "proc:terrain:100:1", "proc:forest:100:1"]
)"))
                         .expand();
    ASSERT_EQ(pts.size(), 6u);
    EXPECT_EQ(axisValues(pts, 0), (std::vector<std::string>{"1", "1", "1", "2", "2", "2"}));
    EXPECT_EQ(pts[1].axisDisplay[1], "proc:terrain:100:1");
    EXPECT_EQ(pts[1].overrides[1].second, "\"proc:terrain:100:1\"");
}

TEST(SweepSpec, ZipPairsValuesAndNeedsEqualLengths)
{
    SpecDir d;
    const auto pts = SweepSpec::fromFile(d.spec(R"(base = "base.toml"
combine = "zip"
[[axis]]
key = "core.count"
values = [1, 2, 4]
[[axis]]
key = "core.rays_in_flight"
values = [8, 4, 2]
)"))
                         .expand();
    ASSERT_EQ(pts.size(), 3u);
    EXPECT_EQ(axisValues(pts, 1), (std::vector<std::string>{"8", "4", "2"}));

    const std::string e = errorOf(d.spec(R"(base = "base.toml"
combine = "zip"
[[axis]]
key = "core.count"
values = [1, 2, 4]
[[axis]]
key = "core.rays_in_flight"
values = [8, 4]
)",
                                         "z.toml"));
    EXPECT_NE(e.find("z.toml:7:"), std::string::npos) << e;
    EXPECT_NE(e.find("equal length"), std::string::npos) << e;
}

TEST(SweepSpec, Pow2AndLinearRanges)
{
    SpecDir d;
    const auto pts = SweepSpec::fromFile(d.spec(R"(base = "base.toml"
[[axis]]
key = "build.grug.grid_cells"
range = {from = 64, to = 512, scale = "pow2"}
)"))
                         .expand();
    EXPECT_EQ(axisValues(pts, 0), (std::vector<std::string>{"64", "128", "256", "512"}));

    const auto lin = SweepSpec::fromFile(d.spec(R"(base = "base.toml"
[[axis]]
key = "core.rays_in_flight"
range = {from = 2, to = 9, scale = "linear", step = 3}
[[axis]]
key = "dram.fixed_latency_ns"
range = {from = 50.0, to = 100.0, step = 25.0}
)"))
                         .expand();
    ASSERT_EQ(lin.size(), 9u);
    EXPECT_EQ(axisValues(lin, 0), (std::vector<std::string>{"2", "2", "2", "5", "5", "5", "8", "8", "8"}));
    EXPECT_EQ(lin[1].axisDisplay[1], "75.0");

    EXPECT_NE(errorOf(d.spec(R"(base = "base.toml"
[[axis]]
key = "core.count"
range = {from = 3, to = 8, scale = "pow2"}
)",
                             "p.toml"))
                  .find("p.toml:4:"),
              std::string::npos);
    EXPECT_NE(errorOf(d.spec(R"(base = "base.toml"
[[axis]]
key = "core.count"
range = {from = 1, to = 8}
)",
                             "l.toml"))
                  .find("range.step: required"),
              std::string::npos);
}

TEST(SweepSpec, ConstraintsDropPoints)
{
    SpecDir d;
    const auto pts = SweepSpec::fromFile(d.spec(R"S(base = "base.toml"
[[axis]]
key = "build.grug.grid_cells"
values = [256, 512, 1024]
[[axis]]
key = "build.grug.fixed_bits"
values = [8, 9]
[constraints]
require = ["build.grug.fixed_bits >= log2(build.grug.grid_cells)", "core.count < 1000"]
)S"))
                         .expand();
    // Kept: (256,8) (256,9) (512,9); 1024 cells need 10 bits.
    ASSERT_EQ(pts.size(), 3u);
    EXPECT_EQ(pts[2].axisDisplay[0], "512");
    EXPECT_EQ(pts[2].axisDisplay[1], "9");

    const std::string e = errorOf(d.spec(R"(base = "base.toml"
[[axis]]
key = "core.count"
values = [1]
[constraints]
require = ["core.count * 2 < 8"]
)",
                                         "c.toml"));
    EXPECT_NE(e.find("c.toml:6: constraints.require: unsupported expression"), std::string::npos) << e;
}

TEST(SweepSpec, SpecErrorsNameFileAndLine)
{
    SpecDir d;
    auto err = [&](const std::string& text) {
        std::string m = errorOf(d.spec(text, "e.toml"), true);
        const std::string path = (d.dir / "e.toml").string();
        if (auto at = m.find(path); at != std::string::npos) m.replace(at, path.size(), "e.toml");
        return m;
    };
    EXPECT_EQ(err("base = \"base.toml\"\nbogus = 1\n[[axis]]\nkey = \"core.count\"\nvalues = [1]\n")
                  .rfind("e.toml:2: bogus: unknown key", 0),
              0u);
    EXPECT_EQ(err("base = \"base.toml\"\n[[axis]]\nkey = \"core.count\"\nvals = [1]\n")
                  .rfind("e.toml:4: axis.vals: unknown key", 0),
              0u);
    EXPECT_EQ(err("base = \"base.toml\"\ncombine = \"cross\"\n[[axis]]\nkey = \"core.count\"\nvalues = [1]\n")
                  .rfind("e.toml:2: combine:", 0),
              0u);
    EXPECT_EQ(err("base = \"base.toml\"\n[[axis]]\nkey = \"core.count\"\nvalues = []\n").rfind("e.toml:4:", 0), 0u);
    EXPECT_EQ(err("base = \"nope.toml\"\n[[axis]]\nkey = \"core.count\"\nvalues = [1]\n")
                  .rfind("e.toml:1: base: file not found", 0),
              0u);
    EXPECT_EQ(err("base = \"base.toml\"\n[[axis]]\nkey = \"core.count\"\nvalues = [1]\n[set]\n\"core.count\" = 2\n")
                  .rfind("e.toml:6: set.core.count: the key is also an axis", 0),
              0u);
}

TEST(SweepSpec, IdsAreStableAndDependOnBase)
{
    SpecDir d;
    const std::string text = R"(base = "base.toml"
[[axis]]
key = "core.count"
values = [1, 2, 4]
[set]
"run.mode" = "functional"
)";
    const auto a = SweepSpec::fromFile(d.spec(text)).expand();
    const auto b = SweepSpec::fromFile(d.spec(text)).expand();
    ASSERT_EQ(a.size(), 3u);
    std::set<std::string> ids;
    for (size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].id, b[i].id);
        EXPECT_EQ(a[i].id.size(), 16u);
        ids.insert(a[i].id);
    }
    EXPECT_EQ(ids.size(), 3u);
    // The same point reached through a different key order has the same id.
    EXPECT_EQ(canonicalOverrides({{"b", "1"}, {"a", "2"}}), canonicalOverrides({{"a", "2"}, {"b", "1"}}));
    // A changed base config changes every id: old results are not reused for it.
    std::ofstream(d.dir / "base.toml") << "[workload]\nwidth = 16\nheight = 8\n";
    EXPECT_NE(SweepSpec::fromFile(d.spec(text)).expand()[0].id, a[0].id);
}

// Ids hash the resolved config: a change in a file the base includes makes new
// points (no stale result is reused).
TEST(SweepSpec, IdsFollowIncludedFilesAndResolvedValues)
{
    SpecDir d;
    std::ofstream(d.dir / "inner.toml") << "[build.grug]\ngrid_cells = 64\n";
    std::ofstream(d.dir / "outer.toml") << "include = [\"inner.toml\"]\n[workload]\nwidth = 16\nheight = 16\n";
    const std::string text = R"(base = "outer.toml"
[[axis]]
key = "core.count"
values = [1, 2]
)";
    const auto a = SweepSpec::fromFile(d.spec(text)).expand();
    ASSERT_EQ(a.size(), 2u);
    std::ofstream(d.dir / "inner.toml") << "[build.grug]\ngrid_cells = 16\n";
    const auto b = SweepSpec::fromFile(d.spec(text)).expand();
    EXPECT_NE(a[0].id, b[0].id) << "an edit in an included file must change the point";
    std::ofstream(d.dir / "inner.toml") << "[build.grug]\ngrid_cells = 64\n";
    EXPECT_EQ(SweepSpec::fromFile(d.spec(text)).expand()[0].id, a[0].id) << "and restoring it restores the id";
    // A point that sets a key to its default value is still a valid, distinct point.
    const std::string err = errorOf(d.spec(R"(base = "outer.toml"
[[axis]]
key = "core.count"
values = [4, 3]
[[axis]]
key = "core.rays_in_flight"
values = [8]
)",
                                           "dup.toml"),
                                    true);
    EXPECT_EQ(err, "") << "distinct configs";
}

TEST(SweepSpec, BadAxisValuesAreReportedForEveryPoint)
{
    SpecDir d;
    const std::string path = d.spec(R"(base = "base.toml"
[[axis]]
key = "build.grug.grid_cells"
values = [64, 100, 3]
[[axis]]
key = "table_memory.porst"
values = [2]
)",
                                    "v.toml");
    const std::string e = errorOf(path, true);
    EXPECT_NE(e.find("3 invalid point(s)"), std::string::npos) << e;
    EXPECT_NE(e.find(path + ":3: build.grug.grid_cells: must be a power of two"), std::string::npos) << e;
    EXPECT_NE(e.find("(got 100)"), std::string::npos) << e;
    EXPECT_NE(e.find("(got 3)"), std::string::npos) << e;
    EXPECT_NE(e.find(path + ":6: unknown key 'table_memory.porst'"), std::string::npos) << e;
}

TEST(SweepSpec, ShippedSweepsExpand)
{
    const fs::path src = fs::path(grug::test::sourceDir()) / "configs" / "sweeps";
    for (const char* name :
         {"grid_resolution.toml", "cores_ports.toml", "latency_inflight.toml", "grug_in_time.toml"}) {
        SCOPED_TRACE(name);
        EXPECT_NO_THROW(EXPECT_GT(SweepSpec::fromFile((src / name).string()).expand().size(), 1u));
    }
    // docs/paper/TIMED.md's sweep: 2 DDA modes x 2 step rates x 3 table caches x 3 grids x 2 fits.
    EXPECT_EQ(SweepSpec::fromFile((src / "grug_in_time.toml").string()).expand().size(), 72u);
}

// A product of axes past a million points is refused before it is formed: seven
// ranges of 100000 values each multiply to 10^35, which overflowed size_t and
// expanded into a wrong, smaller sweep.
TEST(SweepSpec, ProductOfAxesIsBounded)
{
    SpecDir d;
    std::string text = "base = \"base.toml\"\n";
    const char* keys[] = {"core.cycles_node", "core.cycles_leaf",      "core.cycles_triangle", "core.cycles_push",
                          "core.cycles_pop",  "core.cycles_ray_setup", "grug_unit.hash_cycles"};
    for (const char* k : keys)
        text += std::string("[[axis]]\nkey = \"") + k + "\"\nrange = {from = 1, to = 100000, step = 1}\n";
    const std::string e = errorOf(d.spec(text), true);
    EXPECT_NE(e.find("s.toml:6: axis core.cycles_leaf: the product of the axes exceeds 1000000 points"),
              std::string::npos)
        << e;
}

TEST(SweepSpec, FloatRangesGiveTheDecimalsMeant)
{
    SpecDir d;
    const auto pts = SweepSpec::fromFile(d.spec(R"(base = "base.toml"
[[axis]]
key = "lt.quantum_ns"
range = {from = 0.1, to = 0.7, step = 0.1}
)"))
                         .expand();
    // 0.1 + 2 * 0.1 is 0.30000000000000004 in binary; the value meant is 0.3, and the
    // run is given what is shown.
    const std::vector<std::string> want = {"0.1", "0.2", "0.3", "0.4", "0.5", "0.6", "0.7"};
    EXPECT_EQ(axisValues(pts, 0), want);
    for (size_t i = 0; i < pts.size(); ++i) EXPECT_EQ(pts[i].overrides[0].second, want[i]);

    EXPECT_EQ(rangeValue(0.1, 0.1, 2), 0.3);
    EXPECT_EQ(rangeValue(-0.3, 0.1, 3), 0.0); // not 5.55e-17
    EXPECT_FALSE(std::signbit(rangeValue(-0.3, 0.1, 3)));
    EXPECT_EQ(rangeValue(1e-7, 1e-7, 2), 3e-7);
    EXPECT_EQ(rangeValue(0.0, 0.25, 3), 0.75);              // exact values stay
    EXPECT_EQ(rangeValue(1.0, 1.0 / 3.0, 1), 1.3333333333); // within a billionth of a step
    EXPECT_EQ(rangeValue(5e20, 1e20, 1), 6e20);
}

TEST(SweepSpec, ConstraintsThatRemoveEveryPointAreAnError)
{
    SpecDir d;
    const std::string path = d.spec(R"S(base = "base.toml"
[[axis]]
key = "build.grug.grid_cells"
values = [1024]
[[axis]]
key = "build.grug.fixed_bits"
values = [8, 9]
[constraints]
require = ["build.grug.fixed_bits >= log2(build.grug.grid_cells)", "core.count < 1000"]
)S",
                                    "none.toml");
    const std::string e = errorOf(path, true);
    EXPECT_NE(e.find("constraints.require removes every one of the 2 points"), std::string::npos) << e;
    EXPECT_NE(e.find("none.toml:9: 'build.grug.fixed_bits >= log2(build.grug.grid_cells)' removes 2 of 2"),
              std::string::npos)
        << e;
    EXPECT_NE(e.find("'core.count < 1000' removes 0 of 2"), std::string::npos) << e;
}
