// The experiment schema: one typed struct per config table, each filled by
// fromConfig(), which applies defaults, checks ranges and cross-checks keys.
// Modules receive `const Params&` (or their own part of it) in their
// constructors; nothing below the platform reads a Config. Every key, its type,
// default and range is documented in configs/README.md (a test checks that).
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "CoreConfig.h"
#include "DramConfig.h"
#include "GrugUnitConfig.h"
#include "InterconnectKernel.h"
#include "TableKernel.h"
#include "accel/GrugBuilder.h"
#include "accel/KdBuilder.h"
#include "effects/EffectAnalysis.h"
#include "geometry/Ray.h"

namespace grug {

class Config;

struct RunParams {
    enum class Mode { Functional, Lt, At };
    // Which schemes a run traces: a selection (one traced scheme is grug::Scheme).
    enum class Scheme { Kd, Grug, Both };
    using Query = grug::Query; // the kernels' own (geometry/Ray.h): no second enum, no converter
    Mode mode = Mode::Functional;
    Scheme scheme = Scheme::Both;
    Query query = Query::Closest;
    uint64_t seed = 1;
    int64_t maxMemoryMb = 0;         // bound on the memory a run may need (MemoryBudget.h); 0 = auto
    double progressIntervalS = 10.0; // progress lines on a non-terminal stderr; 0 = none

    static RunParams fromConfig(Config& c);
};
const char* modeName(RunParams::Mode m);
const char* schemeName(RunParams::Scheme s); // "kd", "grug", "both"
const char* queryName(RunParams::Query q);

struct WorkloadParams {
    std::string scene; // file, proc: spec, or "" for the embedded default
    int width = 256, height = 256;
    std::string camera;      // "" = first camera, or auto-framed
    std::string raysFile;    // RAYS.csv instead of camera rays
    std::string preset;      // "" or "paper-1080p"
    std::string eye, lookAt; // explicit camera, "x,y,z"; "" = none
    float eyeXyz[3] = {0, 0, 0}, lookAtXyz[3] = {0, 0, 0};
    double fovDeg = 45.8;

    static WorkloadParams fromConfig(Config& c);
};
// "x,y,z": exactly three finite numbers separated by commas (spaces allowed around them).
bool parseXyz(const std::string& text, float out[3]);

struct KdBuildCfg {
    double traversalCost = 15.0, intersectCost = 20.0, emptyBonus = 0.2;
    int maxDepth = 0;          // 0: auto
    uint32_t maxLeafPrims = 0; // 0: SAH alone

    KdBuildParams buildParams() const;
    static KdBuildCfg fromConfig(Config& c);
};

struct GrugBuildCfg {
    uint32_t gridCells = 64; // per axis, power of two
    int log2Cells = 6;       // derived from gridCells
    int fixedBits = 24;
    GridFit gridFit = GridFit::Pow2;
    Threshold threshold = Threshold::Sah;
    uint32_t thresholdValue = 8;
    uint32_t marginUnits = 0; // 0: kDefaultMarginUnits
    uint64_t maxTableMib = 2048;
    TableEncoding table = TableEncoding::Direct;
    uint32_t tableBrick = 8; // brick: cells per brick edge, power of two

    // The forest's free subtrees use the kd build's cost model.
    GrugBuildParams buildParams(const KdBuildCfg& subtree) const;
    static GrugBuildCfg fromConfig(Config& c);
};

// [core]: the core's own CoreConfig (modules/core/engine), plus how many cores
// there are and their clock (which the GrUG units, the interconnect and the table
// memory share).
struct CoreParams : CoreConfig {
    int count = 4;
    double clockMhz = 1000;

    // The clock period in whole picoseconds (every timed block on this clock uses it).
    uint64_t periodPs() const { return uint64_t(1e6 / clockMhz + 0.5); }

    static CoreParams fromConfig(Config& c);
};

// [table_memory]: the table memory's own TableMemoryConfig (modules/tablemem/kernel),
// plus the table cache's geometry (a cache of its own in front of DRAM). Its clock
// period and stats window come from [core] and [stats] (set by Params::fromConfig).
struct TableMemoryParams : TableMemoryConfig {
    int cacheKib = 0; // in DRAM: 0 = no table cache
    uint32_t cacheLineBytes = 64;
    int cacheWays = 4, cacheHitCycles = 2, cacheMshrs = 8;

    static TableMemoryParams fromConfig(Config& c);
};

// [interconnect]: the interconnect's own InterconnectConfig (modules/interconnect/kernel).
// Its clock period, stats window and lt.contention come from [core], [stats] and [lt]
// (set by Params::fromConfig).
struct InterconnectParams : InterconnectConfig {
    static InterconnectParams fromConfig(Config& c);
};

struct CacheParams {
    bool enabled = false;
    int sizeKib = 16;
    uint32_t lineBytes = 64;
    int ways = 4;
    int hitCycles = 2;
    int mshrs = 8;

    // The L2's defaults (the initialisers above are the L1's).
    static CacheParams l2()
    {
        CacheParams p;
        p.sizeKib = 512, p.ways = 16, p.hitCycles = 12, p.mshrs = 32;
        return p;
    }
    // level: "l1" or "l2" (table cache.<level>; the defaults differ per level).
    static CacheParams fromConfig(Config& c, const std::string& level);
};

// [dram]: the DRAM model's own configuration (DramConfig, declared once in
// modules/dram/kernel/DramConfig.h), filled and checked here with each value's origin,
// plus what only the config knows (the preset's name, the import and its warnings).
struct DramParams : DramConfig {
    std::string preset;                        // "", gddr3, gddr6, ddr4: sets the defaults of the keys below
    std::string importPath, importProtocol;    // dram.import: a DRAMsim3 .ini read as a preset
    std::map<std::string, double> importPower; // its [power] section, as read
    std::vector<std::string> warnings;         // settings of the import the model does not honour

    // The DRAM model's configuration (validated again by the model's own rules).
    DramConfig toConfig() const;
    // Peak data bandwidth of all channels, GB/s (1e9 bytes per second).
    double peakGbps() const { return double(channels) * burstBytes / tBurst * clockMHz * 1e-3; }
    static DramParams fromConfig(Config& c);
};

struct LtParams {
    double quantumNs = 100;
    bool contention = true;

    static LtParams fromConfig(Config& c);
};

struct TraceParams {
    std::string vcd, chrome, dram;         // output paths; "" = off
    double maxMb = 512;                    // bound on the DRAM trace
    double vcdMaxMb = 256;                 // bound on the VCD trace (VcdBound.h)
    uint64_t rayBegin = 0, rayEnd = 0;     // rays [rayBegin, rayEnd); rayEnd 0 = rayBegin + 1000
    double timeBeginNs = 0, timeEndNs = 0; // timeEndNs 0 = unbounded

    uint64_t effectiveRayEnd() const { return rayEnd != 0 ? rayEnd : rayBegin + 1000; }
    static TraceParams fromConfig(Config& c);
};

struct StatsParams {
    double windowNs = 1000;
    int64_t maxWindows = 1000000; // bound on every per-window series (memory, stats.json size)

    uint64_t windowPs() const { return uint64_t(windowNs * 1000.0 + 0.5); }

    static StatsParams fromConfig(Config& c);
};

struct EffectsParams {
    using Mode = EffectPolicy::Mode; // auto: on when the scene has the feature (effects/EffectAnalysis.h)
    Mode shadows = Mode::Auto, reflections = Mode::Auto, refractions = Mode::Auto, ao = Mode::Off;
    int aoRays = 4;
    double metallicThreshold = 0.5;
    double mirrorMaxRoughness = 0.1;
    int maxDepth = 2;
    int areaLightSamples = 1;

    static EffectsParams fromConfig(Config& c);
};

// energy.* and area.* (read in Energy.cpp; docs/ENERGY.md gives each figure's source).
struct EnergyParams {
    std::string technology = "45nm"; // a label for the figures below; it rescales nothing
    // SRAM capacity rule: pJ per access = refPj x sqrt(KiB / refKib) x (1 + portFactor (ports - 1)).
    double sramRefPj = 10.0, sramRefKib = 8.0, sramPortEnergyFactor = 0.3;
    double tablePjPerRead = 0;        // 0 = the rule at the table's size
    double doneBufferPjPerAccess = 0; // 0 = the rule at the buffer's size
    uint32_t doneBufferEntryBytes = 16;
    // Core operations, pJ each.
    double pjRaySetup = 80, pjNode = 6.4, pjLeaf = 0.5, pjTriangle = 92, pjPush = 1, pjPop = 1;
    // GrUG-unit operations, pJ each at referenceBits (DDA step scales with N, DDA init with N^2).
    double pjHash = 0.5, pjDdaInit = 16, pjDdaStep = 0.8, pjDdaGroup = 10, pjDoneCheck = 1;
    int referenceBits = 24;
    // Area.
    double sramUm2PerBit = 0.6, sramPortAreaFactor = 0.5, sramBankUm2 = 20000;
    double tableAreaMm2 = 0; // 0 = the rule at the table's size
    double flipFlopUm2 = 4.52, fullAdderUm2 = 4.26, logicOverhead = 2.0;

    static EnergyParams fromConfig(Config& c);
};

struct Params {
    RunParams run;
    WorkloadParams workload;
    KdBuildCfg kd;
    GrugBuildCfg grugBuild;
    CoreParams core;
    GrugUnitConfig grugUnit; // [grug_unit], declared in modules/grug/kernel
    TableMemoryParams table;
    InterconnectParams noc;
    CacheParams l1, l2;
    DramParams dram;
    LtParams lt;
    TraceParams trace;
    StatsParams stats;
    EffectsParams effects;
    EnergyParams energy;

    // Reads every table. The caller then calls c.checkAllRead() (after any other
    // reader of the same Config) to reject unknown keys.
    static Params fromConfig(Config& c);
    // Markdown reference of every key with its default (the tables in configs/README.md).
    static std::string documentation();
};

} // namespace grug
