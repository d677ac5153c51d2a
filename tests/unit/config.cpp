// Experiment configs: includes, --set, presets, every validation error and its
// file:line, unknown-key detection, the resolved round trip, the shipped
// configs/*.toml and the key reference in configs/README.md.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "Config.h"
#include "Params.h"
#include "TestSupport.h"
#include "geometry/Error.h"

using namespace grug;
namespace fs = std::filesystem;

namespace {

std::string writeFile(const std::string& dir, const std::string& name, const std::string& text)
{
    const fs::path p = fs::path(dir) / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p.string();
}

// Runs the whole validation a run does; returns the InputError text ("" when none).
std::string validationError(Config& c)
{
    try {
        Params::fromConfig(c);
        c.checkAllRead();
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

// Validates a one-file config; the file's path in the message reads "x.toml".
std::string fileError(const std::string& toml)
{
    const std::string path = writeFile(test::makeTempDir("cfg"), "x.toml", toml);
    Config c = Config::fromFile(path);
    std::string m = validationError(c);
    for (size_t at; (at = m.find(path)) != std::string::npos;) m.replace(at, path.size(), "x.toml");
    return m;
}

fs::path sourceDir()
{
    return grug::test::sourceDir();
}

std::string readText(const fs::path& p)
{
    std::ifstream in(p);
    std::ostringstream os;
    os << in.rdbuf();
    return os.str();
}

} // namespace

TEST(Config, DefaultsWithoutAFile)
{
    Config c;
    const Params p = Params::fromConfig(c);
    c.checkAllRead();
    EXPECT_EQ(p.core.count, 4);
    EXPECT_EQ(p.grugBuild.gridCells, 64u);
    EXPECT_EQ(p.grugBuild.log2Cells, 6);
    EXPECT_EQ(p.run.scheme, RunParams::Scheme::Both);
    EXPECT_EQ(p.dram.scheduler, DramScheduler::FrFcfs);
    EXPECT_EQ(p.l1.sizeKib, 16);
    EXPECT_EQ(p.l2.sizeKib, 512);
    EXPECT_EQ(p.l2.ways, 16);
    EXPECT_EQ(p.effects.ao, EffectsParams::Mode::Off);
    EXPECT_EQ(p.trace.effectiveRayEnd(), 1000u);
    EXPECT_EQ(c.origin("core.count"), "default");
}

TEST(Config, IncludesApplyFirstInOrderAndTheIncludingFileWins)
{
    const std::string dir = test::makeTempDir("cfg_inc");
    writeFile(dir, "parts/a.toml", "[core]\ncount = 3\nrays_in_flight = 16\n");
    writeFile(dir, "parts/b.toml", "include = \"c.toml\"\n[core]\ncount = 5\n");
    writeFile(dir, "parts/c.toml", "[core]\ncount = 7\ncycles_pop = 9\n[dram]\nchannels = 16\n");
    const std::string top = writeFile(dir, "top.toml",
                                      "include = [\"parts/a.toml\", \"parts/b.toml\"]\n"
                                      "[core]\nclock_mhz = 700\n"
                                      "[dram]\nbanks = 4\n");
    Config c = Config::fromFile(top);
    const Params p = Params::fromConfig(c);
    c.checkAllRead();
    EXPECT_EQ(p.core.count, 5);         // b after a, b over its own include c
    EXPECT_EQ(p.core.raysInFlight, 16); // from a
    EXPECT_EQ(p.core.cyclesPop, 9);     // from c, resolved relative to b
    EXPECT_EQ(p.core.clockMhz, 700.0);  // the including file
    EXPECT_EQ(p.dram.channels, 16u);    // tables merge deeply
    EXPECT_EQ(p.dram.banks, 4u);
    EXPECT_EQ(c.origin("core.count"), (fs::path(dir) / "parts/b.toml").lexically_normal().string() + ":3");

    writeFile(dir, "over.toml", "include = \"top.toml\"\n[core]\ncount = 9\n");
    Config c2 = Config::fromFile(dir + "/over.toml");
    EXPECT_EQ(Params::fromConfig(c2).core.count, 9);
}

TEST(Config, IncludeCycleIsAnError)
{
    const std::string dir = test::makeTempDir("cfg_cycle");
    writeFile(dir, "a.toml", "include = \"b.toml\"\n");
    writeFile(dir, "b.toml", "\ninclude = \"a.toml\"\n");
    try {
        Config::fromFile(dir + "/a.toml");
        FAIL() << "expected an include cycle error";
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("include cycle"), std::string::npos) << m;
        EXPECT_NE(m.find("b.toml:2:"), std::string::npos) << m;
        EXPECT_NE(m.find("a.toml -> "), std::string::npos) << m;
    }
    writeFile(dir, "self.toml", "include = \"self.toml\"\n");
    EXPECT_THROW(Config::fromFile(dir + "/self.toml"), InputError);
}

TEST(Config, MissingIncludeAndMissingFileNameTheFile)
{
    const std::string dir = test::makeTempDir("cfg_missing");
    writeFile(dir, "a.toml", "[core]\ncount = 2\n");
    writeFile(dir, "b.toml", "include = [\"a.toml\", \"nope.toml\"]\n");
    try {
        Config::fromFile(dir + "/b.toml");
        FAIL();
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("b.toml:1: include 'nope.toml': file not found"), std::string::npos) << m;
    }
    try {
        Config::fromFile(dir + "/absent.toml");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("absent.toml"), std::string::npos) << e.what();
    }
    writeFile(dir, "c.toml", "include = 5\n");
    EXPECT_THROW(Config::fromFile(dir + "/c.toml"), InputError);
}

TEST(Config, SyntaxErrorCarriesFileAndLine)
{
    const std::string path = writeFile(test::makeTempDir("cfg_syntax"), "bad.toml", "[core]\ncount = = 3\n");
    try {
        Config::fromFile(path);
        FAIL();
    } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()).rfind(path + ":2:", 0), 0u) << e.what();
    }
}

TEST(Config, SetOverridesIntStringBoolAndFiles)
{
    const std::string path = writeFile(test::makeTempDir("cfg_set"), "x.toml", "[core]\ncount = 2\n");
    Config c = Config::fromFile(path);
    c.set("core.count", "8");
    c.set("dram.scheduler", "fcfs");          // bare word: a string
    c.set("workload.camera", "\"Camera 2\""); // quoted TOML string
    c.set("cache.l1.enabled", "true");
    c.setAssignment("core.clock_mhz = 1.5e3");
    c.setAssignment("build.kd.empty_bonus=0"); // an int where a float is expected
    const Params p = Params::fromConfig(c);
    c.checkAllRead();
    EXPECT_EQ(p.core.count, 8);
    EXPECT_EQ(p.dram.scheduler, DramScheduler::Fcfs);
    EXPECT_EQ(p.workload.camera, "Camera 2");
    EXPECT_TRUE(p.l1.enabled);
    EXPECT_EQ(p.core.clockMhz, 1500.0);
    EXPECT_EQ(p.kd.emptyBonus, 0.0);
    EXPECT_EQ(c.origin("core.count"), "--set");
    EXPECT_THROW(c.setAssignment("novalue"), InputError);
    EXPECT_THROW(c.setAssignment("=3"), InputError);
    EXPECT_THROW(c.set("core..count", "3"), InputError);
}

TEST(Config, SetOfAnUnknownKeyIsReportedWithSetAsOrigin)
{
    Config c;
    c.set("core.cont", "8");
    EXPECT_EQ(validationError(c), "--set: unknown key 'core.cont' (did you mean 'core.count'?)");
}

TEST(Config, SetWithTheWrongTypeNamesSet)
{
    Config c;
    c.set("core.count", "many");
    EXPECT_EQ(validationError(c), "--set: core.count: expected an integer (got \"many\")");
}

TEST(Config, ErrorMessagesCarryFileLineKeyAndValue)
{
    EXPECT_EQ(fileError("[core]\ncount = 0\n"), "x.toml:2: core.count: must be in 1..1024 (got 0)");
    EXPECT_EQ(fileError("[core]\n\ncount = \"four\"\n"), "x.toml:3: core.count: expected an integer (got \"four\")");
    EXPECT_EQ(fileError("[core]\ncount = 2.5\n"), "x.toml:2: core.count: expected an integer (got 2.5)");
    EXPECT_EQ(fileError("[core]\ncount = 2000\n"), "x.toml:2: core.count: must be in 1..1024 (got 2000)");
    EXPECT_EQ(fileError("[dram]\nscheduler = \"lifo\"\n"),
              "x.toml:2: dram.scheduler: must be one of frfcfs, fcfs (got \"lifo\")");
    EXPECT_EQ(fileError("[run]\nmode = 3\n"), "x.toml:2: run.mode: must be one of functional, lt, at (got 3)");
    EXPECT_EQ(fileError("[build.grug]\ngrid_cells = 100\n"),
              "x.toml:2: build.grug.grid_cells: must be a power of two in 1..1024 (got 100)");
    EXPECT_EQ(fileError("[build.grug]\ngrid_cells = 2048\n"),
              "x.toml:2: build.grug.grid_cells: must be a power of two in 1..1024 (got 2048)");
    EXPECT_EQ(fileError("[build.kd]\nempty_bonus = 1.5\n"),
              "x.toml:2: build.kd.empty_bonus: must be in 0.0..1.0 (got 1.5)");
    EXPECT_EQ(fileError("[cache.l1]\nenabled = 1\n"), "x.toml:2: cache.l1.enabled: expected true or false (got 1)");
    EXPECT_EQ(fileError("[workload]\ncamera = 7\n"), "x.toml:2: workload.camera: expected a string (got 7)");
    EXPECT_EQ(fileError("[core]\nclock_mhz = \"fast\"\n"),
              "x.toml:2: core.clock_mhz: expected a number (got \"fast\")");
    EXPECT_EQ(fileError("[core]\ncount = [1, 2]\n").rfind("x.toml:2: core.count: expected an integer", 0), 0u);
}

// fuzz_config's first finding: an array or inline table holding a float below 1 went
// through toml++'s formatter, whose width estimate casts a negative log10 to size_t
// (undefined behaviour; UBSan stops the run). Such values are now rendered by Config.
TEST(Config, ArrayAndTableValuesAreShownAsTomlInErrors)
{
    EXPECT_EQ(fileError("[workload]\neye = [0.5, -0.25, 1e-300]\n"),
              "x.toml:2: workload.eye: expected a string (got [0.5, -0.25, 1e-300])");
    EXPECT_EQ(fileError("[core]\ncount = [[0.1], {a = 0.2, \"b c\" = [true, \"x\"]}]\n"),
              "x.toml:2: core.count: expected an integer (got [[0.1], {a = 0.2, \"b c\" = [true, \"x\"]}])");
    EXPECT_EQ(fileError("[core]\ncount = 1979-05-27\n"), "x.toml:2: core.count: expected an integer (got 1979-05-27)");
}

TEST(Config, ZeroCoresMessage)
{
    const std::string m = fileError("[core]\ncount = 0\n");
    EXPECT_NE(m.find("core.count: must be in 1..1024 (got 0)"), std::string::npos) << m;
    Config c;
    c.set("core.count", "0");
    EXPECT_EQ(validationError(c), "--set: core.count: must be in 1..1024 (got 0)");
}

TEST(Config, FixedBitsBelowLog2GridCellsNamesBothKeys)
{
    const std::string m = fileError("[build.grug]\ngrid_cells = 1024\nfixed_bits = 8\n");
    // Both keys come from the same file: the error lands on fixed_bits.
    EXPECT_EQ(m.rfind("x.toml:3: build.grug.fixed_bits: must be at least log2(build.grug.grid_cells) = 10", 0), 0u)
        << m;
    EXPECT_NE(m.find("build.grug.grid_cells = 1024, x.toml:2"), std::string::npos) << m;
    EXPECT_NE(m.find("(got 8)"), std::string::npos) << m;

    // Raising the grid over a file's fixed_bits blames the grid, the later key.
    const std::string p2 = writeFile(test::makeTempDir("cfg_bits"), "y.toml", "[build.grug]\nfixed_bits = 9\n");
    Config c = Config::fromFile(p2);
    c.set("build.grug.grid_cells", "1024");
    const std::string m2 = validationError(c);
    EXPECT_EQ(
        m2.rfind("--set: build.grug.grid_cells: log2 of it (10) exceeds build.grug.fixed_bits = 9 (" + p2 + ":2)", 0),
        0u)
        << m2;
    EXPECT_EQ(fileError("[build.grug]\ngrid_cells = 512\nfixed_bits = 9\n"), "");
}

TEST(Config, OtherCrossChecks)
{
    EXPECT_EQ(fileError("[cache.l1]\nsize_kib = 12\n").rfind("x.toml:2: cache.l1.size_kib: must be line_bytes", 0), 0u);
    EXPECT_EQ(fileError("[cache.l2]\nsize_kib = 768\nways = 12\n"), ""); // 1024 sets
    EXPECT_NE(fileError("[table_memory]\ncache_kib = 64\n").find("table_memory.cache_kib"), std::string::npos);
    EXPECT_EQ(fileError("[table_memory]\norganisation = \"dram\"\ncache_kib = 64\n"), "");
    EXPECT_NE(fileError("[trace]\nray_begin = 10\nray_end = 5\n").find("trace.ray_end: must be 0 or greater"),
              std::string::npos);
    EXPECT_EQ(fileError("[dram]\nt_rcd = 30\n"), "x.toml:2: dram.t_rcd: must not exceed dram.t_ras = 28 (got 30)");
    EXPECT_EQ(fileError("[dram]\nt_rcd = 30\nt_ras = 20\n"),
              "x.toml:3: dram.t_ras: must be at least dram.t_rcd = 30 (got 20)");
    EXPECT_NE(fileError("[dram]\nrefresh = true\nt_rfc = 9000\n").find("dram.t_rfc"), std::string::npos);
    EXPECT_NE(fileError("[dram]\nbanks = 6\n").find("dram.banks: must be a power of two"), std::string::npos);
    // Values the DRAM model refuses are refused here, with their origin, in every mode.
    for (const char* k : {"t_rcd", "t_cl", "t_rp", "t_ras"}) {
        const std::string e = fileError(std::string("[dram]\n") + k + " = 0\n");
        EXPECT_EQ(e.rfind(std::string("x.toml:2: dram.") + k + ":", 0), 0u) << e;
    }
    // The model needs t_refi > t_rfc + t_rp + max(t_ras, t_burst, t_rtp) + t_rcd: a row
    // opens, is read and closes between two refreshes (100 + 12 + 28 + 12 = 152 here).
    const std::string r = fileError("[dram]\nrefresh = true\nt_rp = 12\nt_rfc = 100\nt_refi = 152\n");
    EXPECT_TRUE(r.rfind("x.toml:4: dram.t_rfc:", 0) == 0 || r.rfind("x.toml:5: dram.t_refi:", 0) == 0) << r;
    EXPECT_NE(r.find("dram.t_rp"), std::string::npos) << r;
    EXPECT_EQ(fileError("[dram]\nrefresh = true\nt_rp = 12\nt_rfc = 100\nt_refi = 153\n"), "");
}

TEST(Config, LtRefusesFixedPriorityArbitration)
{
    const std::string why = "interconnect.arbitration: run.mode = \"lt\" cannot model it: LT books the request "
                            "calendar in call order and has no arbiter; use run.mode = \"at\" (got \"fixed_priority\")";
    EXPECT_EQ(fileError("[run]\nmode = \"lt\"\n[interconnect]\narbitration = \"fixed_priority\"\n"),
              "x.toml:4: " + why);
    for (const char* mode : {"at", "functional"})
        EXPECT_EQ(fileError(std::string("[run]\nmode = \"") + mode +
                            "\"\n[interconnect]\narbitration = \"fixed_priority\"\n"),
                  "")
            << mode;
    EXPECT_EQ(fileError("[run]\nmode = \"lt\"\n[interconnect]\narbitration = \"round_robin\"\n"), "");
    // Whichever sets the mode (here --mode after the file), the error names the arbitration key.
    const std::string path =
        writeFile(test::makeTempDir("cfg"), "x.toml", "[interconnect]\narbitration = \"fixed_priority\"\n");
    Config c = Config::fromFile(path);
    c.set("run.mode", "lt", "--mode");
    EXPECT_EQ(validationError(c), path + ":2: " + why);
}

TEST(Config, UnknownKeysAreListedWithSuggestions)
{
    EXPECT_EQ(fileError("[core]\ncont = 4\n"), "x.toml:2: unknown key 'core.cont' (did you mean 'core.count'?)");
    const std::string m = fileError("[core]\ncount = 4\ncont = 4\n[dram]\nsheduler = \"fcfs\"\n[zebra]\nstripes = 3\n");
    EXPECT_EQ(m, "x.toml:3: unknown key 'core.cont' (did you mean 'core.count'?)\n"
                 "x.toml:5: unknown key 'dram.sheduler' (did you mean 'dram.scheduler'?)\n"
                 "x.toml:7: unknown key 'zebra.stripes'");
    // A value where a table is expected, and a table where a value is: both unknown.
    EXPECT_NE(fileError("[core.count]\nx = 1\n").find("unknown key 'core.count.x'"), std::string::npos);
    EXPECT_NE(fileError("cache = 3\n").find("unknown key 'cache'"), std::string::npos);
}

TEST(Config, ResolvedTomlRoundTripsAndIsIdempotent)
{
    const std::string dir = test::makeTempDir("cfg_resolved");
    const std::string path = writeFile(dir, "x.toml",
                                       "[core]\ncount = 12\nclock_mhz = 1234.5\n"
                                       "[build.grug]\ngrid_cells = 256\nthreshold = \"cells\"\n"
                                       "[dram]\npreset = \"ddr4\"\nt_cl = 20\n"
                                       "[workload]\ncamera = \"a \\\"quoted\\\" name\\\\\"\n"
                                       "[trace]\ntime_end_ns = 1e9\n");
    Config c = Config::fromFile(path);
    c.set("cache.l2.enabled", "true");
    const Params p = Params::fromConfig(c);
    c.checkAllRead();
    const std::string text = c.resolvedToml();

    const std::string again = writeFile(dir, "resolved.toml", text);
    Config c2 = Config::fromFile(again);
    const Params p2 = Params::fromConfig(c2);
    c2.checkAllRead();
    EXPECT_EQ(c2.resolvedToml(), text);
    EXPECT_EQ(p2.core.count, 12);
    EXPECT_EQ(p2.core.clockMhz, p.core.clockMhz);
    EXPECT_EQ(p2.grugBuild.gridCells, 256u);
    EXPECT_EQ(p2.grugBuild.threshold, Threshold::Cells);
    EXPECT_EQ(p2.dram.tCl, 20u);
    EXPECT_EQ(p2.dram.tRcd, 22u);
    EXPECT_EQ(p2.dram.channels, 2u);
    EXPECT_EQ(p2.workload.camera, "a \"quoted\" name\\");
    EXPECT_EQ(p2.trace.timeEndNs, 1e9);
    EXPECT_TRUE(p2.l2.enabled);
    EXPECT_EQ(p2.kd.emptyBonus, 0.2);

    // Every registered key is in the text, and a default config gives the same keys.
    Config d;
    Params::fromConfig(d);
    for (const Config::KeyInfo& k : d.registeredKeys()) {
        const std::string leaf = k.key.substr(k.key.rfind('.') + 1);
        EXPECT_NE(text.find("\n" + leaf + " = "), std::string::npos) << k.key;
    }
    EXPECT_NE(text.find("[cache.l1]\nenabled = false\n"), std::string::npos) << text;
    EXPECT_EQ(d.registeredKeys().size(), c.registeredKeys().size());
}

TEST(Config, ResolvedJsonIsNestedAndTyped)
{
    Config c;
    c.set("core.count", "6");
    Params::fromConfig(c);
    const nlohmann::json j = c.resolvedJson();
    EXPECT_EQ(j["core"]["count"], 6);
    EXPECT_EQ(j["build"]["grug"]["grid_cells"], 64);
    EXPECT_EQ(j["cache"]["l2"]["size_kib"], 512);
    EXPECT_EQ(j["dram"]["scheduler"], "frfcfs");
    EXPECT_TRUE(j["build"]["kd"]["empty_bonus"].is_number_float());
    EXPECT_EQ(j["lt"]["contention"], true);
}

TEST(Config, DramPresetsApplyAndExplicitKeysOverrideThem)
{
    const std::string dir = test::makeTempDir("cfg_preset");
    {
        Config c;
        c.set("dram.preset", "gddr3");
        const DramParams d = Params::fromConfig(c).dram;
        EXPECT_EQ(d.clockMHz, 1100.0);
        EXPECT_EQ(d.channels, 8u);
        EXPECT_EQ(d.tRcd, 12);
        EXPECT_EQ(d.tRas, 28);
        EXPECT_NEAR(d.peakGbps(), 140.8, 1e-9);
        c.checkAllRead();
    }
    {
        Config c;
        c.set("dram.preset", "gddr6");
        const DramParams d = Params::fromConfig(c).dram;
        EXPECT_EQ(d.clockMHz, 1750.0);
        EXPECT_EQ(d.banks, 16u);
        EXPECT_EQ(d.channels, 16u);
        EXPECT_EQ(d.tCl, 24);
        EXPECT_EQ(d.tRas, 54);
        EXPECT_NEAR(d.peakGbps(), 448.0, 1e-9);
    }
    {
        Config c;
        c.set("dram.preset", "ddr4");
        const DramParams d = Params::fromConfig(c).dram;
        EXPECT_EQ(d.clockMHz, 1600.0);
        EXPECT_EQ(d.tRcd, 22);
        EXPECT_EQ(d.tRas, 52);
        EXPECT_EQ(d.burstBytes, 64u);
        EXPECT_EQ(d.channels, 2u);
        EXPECT_NEAR(d.peakGbps(), 51.2, 1e-9);
    }
    // Keys beside the preset override it; keys from an included file do not.
    writeFile(dir, "low.toml", "[dram]\nt_rcd = 99\nt_ras = 100\nt_cl = 13\n");
    const std::string top =
        writeFile(dir, "top.toml", "include = \"low.toml\"\n[dram]\npreset = \"gddr6\"\nt_cl = 30\n");
    {
        Config c = Config::fromFile(top);
        const DramParams d = Params::fromConfig(c).dram;
        c.checkAllRead();
        EXPECT_EQ(d.tRcd, 24); // preset over the included file
        EXPECT_EQ(d.tRas, 54);
        EXPECT_EQ(d.tCl, 30); // beside the preset
        EXPECT_NE(c.origin("dram.t_rcd").find("(dram.preset = \"gddr6\")"), std::string::npos)
            << c.origin("dram.t_rcd");
    }
    {
        // --set beats the preset in either order, and a --set preset beats the files.
        Config c = Config::fromFile(top);
        c.set("dram.t_rp", "40");
        c.set("dram.preset", "ddr4");
        const DramParams d = Params::fromConfig(c).dram;
        EXPECT_EQ(d.tRp, 40);
        EXPECT_EQ(d.tCl, 22);
        EXPECT_EQ(d.clockMHz, 1600.0);
    }
    {
        // A preset value that breaks a cross-check with an explicit key names both.
        Config c;
        c.set("dram.preset", "gddr3");
        c.set("dram.t_ras", "5");
        EXPECT_EQ(validationError(c), "--set: dram.t_ras: must be at least dram.t_rcd = 12 (got 5)");
    }
}

TEST(Config, WorkloadPresetSetsThePaperResolution)
{
    const std::string dir = test::makeTempDir("cfg_wpreset");
    writeFile(dir, "base.toml", "[workload]\nwidth = 64\nheight = 32\n");
    const std::string top = writeFile(dir, "p.toml", "include = \"base.toml\"\n[workload]\npreset = \"paper-1080p\"\n");
    Config c = Config::fromFile(top);
    WorkloadParams w = Params::fromConfig(c).workload;
    c.checkAllRead();
    EXPECT_EQ(w.width, 1920);
    EXPECT_EQ(w.height, 1080);

    Config c2 = Config::fromFile(top);
    c2.set("workload.width", "320");
    w = Params::fromConfig(c2).workload;
    EXPECT_EQ(w.width, 320);
    EXPECT_EQ(w.height, 1080);
    EXPECT_NE(
        fileError("[workload]\npreset = \"paper-4k\"\n").find("workload.preset: must be one of \"\", paper-1080p"),
        std::string::npos);
}

TEST(Config, ShippedConfigsLoadAndValidate)
{
    const fs::path configs = sourceDir() / "configs";
    ASSERT_TRUE(fs::exists(configs / "base.toml")) << configs;
    int n = 0;
    for (const auto& entry : fs::directory_iterator(configs)) {
        if (entry.path().extension() != ".toml") continue;
        ++n;
        Config c = Config::fromFile(entry.path().string());
        EXPECT_EQ(validationError(c), "") << entry.path();
    }
    EXPECT_GE(n, 4);

    // base.toml spells out every key at its default.
    Config base = Config::fromFile((configs / "base.toml").string());
    Params::fromConfig(base);
    Config none;
    Params::fromConfig(none);
    EXPECT_EQ(base.resolvedToml(), none.resolvedToml());
    for (const Config::KeyInfo& k : none.registeredKeys())
        EXPECT_TRUE(base.has(k.key)) << k.key << " missing from base.toml";

    Config paper = Config::fromFile((configs / "paper-2009.toml").string());
    const Params pp = Params::fromConfig(paper);
    EXPECT_EQ(pp.workload.width, 1920);
    EXPECT_EQ(pp.workload.height, 1080);
    EXPECT_EQ(pp.grugBuild.gridCells, 512u);
    EXPECT_EQ(pp.core.count, 30);
    EXPECT_EQ(pp.core.clockMhz, 1296.0);
    EXPECT_EQ(pp.dram.clockMHz, 1100.0); // gddr3 preset over base.toml's explicit 1000
    EXPECT_TRUE(pp.table.inDram);
    EXPECT_EQ(pp.table.cacheKib, 0);

    Config modern = Config::fromFile((configs / "modern.toml").string());
    const Params pm = Params::fromConfig(modern);
    EXPECT_EQ(pm.core.count, 64);
    EXPECT_EQ(pm.dram.banks, 16u);
    EXPECT_EQ(pm.dram.clockMHz, 1750.0);
    EXPECT_TRUE(pm.l1.enabled && pm.l2.enabled);
    EXPECT_EQ(pm.table.banks, 16u);
}

TEST(Config, ReadmeDocumentsEveryKey)
{
    const std::string readme = readText(sourceDir() / "configs" / "README.md");
    ASSERT_FALSE(readme.empty());
    Config c;
    Params::fromConfig(c);
    ASSERT_GT(c.registeredKeys().size(), 90u);
    // Name, type, default and range must be current; the wording of the meaning may differ.
    for (const Config::KeyInfo& k : c.registeredKeys()) {
        const std::string row = "| `" + k.key + "` | " + k.type + " | `" + k.defaultToml + "` | " + k.range + " | ";
        EXPECT_NE(readme.find(row), std::string::npos)
            << k.key << " is missing or stale in configs/README.md; expected a row starting\n"
            << row;
        EXPECT_FALSE(k.doc.empty()) << k.key;
    }
    const std::string doc = Params::documentation();
    EXPECT_NE(doc.find("| `core.count` | int | `4` | 1..1024 |"), std::string::npos) << doc;
    EXPECT_NE(doc.find("### `[cache.l2]`"), std::string::npos);
}

TEST(Config, DramRulesBetweenBanksAreCheckedWithTheirOrigin)
{
    EXPECT_EQ(fileError("[dram]\nbanks = 8\nbank_groups = 16\n"),
              "x.toml:3: dram.bank_groups: must not exceed dram.banks = 8 (got 16)");
    EXPECT_EQ(fileError("[dram]\naddress_mapping = \"rocobach\"\n"),
              "x.toml:2: dram.address_mapping: must be six distinct two-letter fields of ch, ra, bg, ba, ro, co, "
              "most significant first, e.g. \"rarocobgbach\" (got \"rocobach\")");
    EXPECT_EQ(fileError("[dram]\naddress_mapping = \"chrobabgraco\"\n"),
              "x.toml:2: dram.address_mapping: fields with bits lie above ro in \"chrobabgraco\", so dram.rows must "
              "give the row count (got \"chrobabgraco\")");
    EXPECT_EQ(fileError("[dram]\nrows = 1000\n"), "x.toml:2: dram.rows: must be 0 or a power of two (got 1000)");
    // DramConfig::conflict's rules, each naming the key written (or, on a tie, its own key).
    EXPECT_EQ(fileError("[dram]\nrefresh = true\nt_refi = 200\n"),
              "x.toml:3: dram.t_refi: must be greater than dram.t_rfc + dram.t_rp + max(dram.t_ras, dram.t_burst, "
              "dram.t_rtp) + dram.t_rcd = 160 + 12 + 28 + 12 when refresh is on (a row must open, be read and close "
              "between two refreshes) (got 200)");
    EXPECT_EQ(fileError("[dram]\nrefresh = true\nt_rfc = 7750\n"),
              "x.toml:3: dram.t_rfc: must be less than dram.t_refi - dram.t_rp - max(dram.t_ras, dram.t_burst, "
              "dram.t_rtp) - dram.t_rcd = 7800 - (12 + 28 + 12) when refresh is on (a row must open, be read and "
              "close between two refreshes) (got 7750)");
    EXPECT_EQ(fileError("[dram]\nrow_bytes = 64\nburst_bytes = 128\n"),
              "x.toml:3: dram.burst_bytes: must not exceed dram.row_bytes = 64 (got 128)");
    Config c;
    c.set("dram.bank_groups", "4");
    c.set("dram.t_faw", "30");
    const Params p = Params::fromConfig(c);
    EXPECT_EQ(p.dram.bankGroups, 4u);
    EXPECT_EQ(p.dram.tFaw, 30u);
    EXPECT_EQ(p.dram.tCcdL, 0u); // off unless set
}

// dram.import acts as a preset written where it is: relative to the file naming it,
// overridden by keys beside it, later files and --set; a missing file names the key.
TEST(Config, DramImportIsAPresetAtItsPlace)
{
    const std::string dir = test::makeTempDir("imp");
    const std::string ini = readText(sourceDir() / "configs" / "dram" / "ddr4-2400-x16.ini");
    ASSERT_FALSE(ini.empty());
    writeFile(dir, "devices/part.ini", ini);
    const std::string top = writeFile(dir, "exp/top.toml", "[dram]\nimport = \"../devices/part.ini\"\nt_cl = 20\n");
    Config c = Config::fromFile(top);
    c.set("dram.t_rcd", "18");
    const Params p = Params::fromConfig(c);
    c.checkAllRead();
    EXPECT_EQ(p.dram.clockMHz, 1000.0 / 0.833);
    EXPECT_EQ(p.dram.bankGroups, 2u);
    EXPECT_EQ(p.dram.banks, 8u);
    EXPECT_EQ(p.dram.tFaw, 36u);
    EXPECT_EQ(p.dram.tRp, 17u);  // from the file
    EXPECT_EQ(p.dram.tCl, 20u);  // written beside the import
    EXPECT_EQ(p.dram.tRcd, 18u); // --set
    EXPECT_EQ(p.dram.importProtocol, "DDR4");
    ASSERT_EQ(p.dram.warnings.size(), 1u); // one warning lists every unhonoured setting
    EXPECT_NE(p.dram.warnings[0].find("tWR = 18"), std::string::npos) << p.dram.warnings[0];
    EXPECT_NE(p.dram.warnings[0].find("IDD2P"), std::string::npos) << p.dram.warnings[0];
    EXPECT_EQ(p.dram.warnings[0].find("IDD0"), std::string::npos) << p.dram.warnings[0]; // read: dram.power.idd0
    EXPECT_EQ(p.dram.power.idd0, 60.0);
    EXPECT_EQ(p.dram.power.devices, 4u);
    EXPECT_NE(c.origin("dram.t_rp").find("dram.import"), std::string::npos) << c.origin("dram.t_rp");

    // A preset written in a later file wins over the import; a missing file is an error.
    const std::string over = writeFile(dir, "exp/over.toml", "include = [\"top.toml\"]\n[dram]\npreset = \"gddr3\"\n");
    Config o = Config::fromFile(over);
    EXPECT_EQ(Params::fromConfig(o).dram.clockMHz, 1100.0);
    const std::string bad = writeFile(dir, "exp/bad.toml", "[dram]\nimport = \"nowhere.ini\"\n");
    Config b = Config::fromFile(bad);
    const std::string m = validationError(b);
    EXPECT_NE(m.find("dram.import"), std::string::npos) << m;
    EXPECT_NE(m.find("nowhere.ini"), std::string::npos) << m;
}

TEST(Config, AFlagsErrorNamesTheFlagNotSet)
{
    Config c;
    c.set("workload.width", "0", "--width");
    EXPECT_EQ(validationError(c), "--width: workload.width: must be in 1..16384 (got 0)");
    Config d;
    d.set("run.mode", "fast", "--mode");
    EXPECT_EQ(validationError(d), "--mode: run.mode: must be one of functional, lt, at (got \"fast\")");
    // A cross-check names the flag of the key it blames.
    Config e;
    e.set("workload.eye", "\"1,2,3\"", "--set");
    e.set("workload.look_at", "\"1,2,3\"", "--look");
    EXPECT_EQ(validationError(e), "--look: workload.look_at: must differ from workload.eye (got \"1,2,3\")");
}

TEST(Config, EyeAndLookAtTakeExactlyThreeNumbers)
{
    float v[3] = {0, 0, 0};
    EXPECT_TRUE(parseXyz("1,2,3", v));
    EXPECT_EQ(v[0], 1.0f);
    EXPECT_EQ(v[2], 3.0f);
    EXPECT_TRUE(parseXyz(" -1.5 , 2e3 ,3 ", v));
    EXPECT_EQ(v[1], 2000.0f);
    for (const char* bad :
         {"1,2,3,4", "1,2", "1,2,3,", "1,2,3x", "1;2;3", "", "1,,3", "nan,0,0", "1e40,0,0", "inf,1,2"})
        EXPECT_FALSE(parseXyz(bad, v)) << bad;

    for (const char* key : {"workload.eye", "workload.look_at"}) {
        Config c;
        c.set("workload.eye", "\"0,0,5\"");
        c.set("workload.look_at", "\"0,0,0\"");
        c.set(key, "\"1,2,3,4\"");
        const std::string m = validationError(c);
        EXPECT_EQ(m, std::string("--set: ") + key + ": must be exactly 3 finite numbers \"x,y,z\" (got \"1,2,3,4\")");
    }
}

TEST(Config, ALeafWhereATableIsIsAnUnknownKeyWhateverSetsKeysUnderIt)
{
    // No schema key is also a table of other keys: so a leaf at a table's name is
    // never a key, whatever layer writes keys under it.
    Config all;
    Params::fromConfig(all);
    for (const Config::KeyInfo& k : all.registeredKeys())
        for (const Config::KeyInfo& o : all.registeredKeys())
            EXPECT_NE(o.key.rfind(k.key + ".", 0), 0u) << k.key << " is a key and a table (" << o.key << ")";

    const std::string dir = test::makeTempDir("cfg_leaf");
    const std::string path = writeFile(dir, "x.toml", "run = 5\n");
    Config c = Config::fromFile(path);
    c.set("run.mode", "at", "--mode"); // what `--mode at` does
    EXPECT_EQ(validationError(c), path + ":1: unknown key 'run'");
    Config without = Config::fromFile(path);
    EXPECT_EQ(validationError(without), path + ":1: unknown key 'run'");
    // The other way round: a leaf over a file's table.
    Config d = Config::fromFile(writeFile(dir, "y.toml", "[run]\nmode = \"at\"\n"));
    d.set("run", "5");
    EXPECT_TRUE(d.has("run.mode")); // kept: the leaf does not erase the file's keys
    EXPECT_EQ(validationError(d), "--set: unknown key 'run'");
}
