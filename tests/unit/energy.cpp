// On-chip energy and area, closed form: energy = sum(count x pJ) on a tiny known
// case (with the N scaling of the DDA), the SRAM capacity rule, the functional DRAM
// read-burst count, and the GrUG unit's area formula at two widths.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "Config.h"
#include "Energy.h"
#include "Params.h"
#include "geometry/Error.h"

using namespace grug;

namespace {

Params params(const std::vector<std::string>& sets)
{
    Config c;
    for (const auto& s : sets) c.setAssignment(s);
    Params p = Params::fromConfig(c);
    c.checkAllRead();
    return p;
}

SchemeStats tinyGrug()
{
    SchemeStats st;
    st.scheme = Scheme::Grug;
    st.rays = 2;
    st.ops.nodeVisits = 10;
    st.ops.leafVisits = 3;
    st.ops.triTests = 4;
    st.ops.pushes = 2;
    st.ops.pops = 1;
    st.ops.hashLookups = 3;
    st.ops.groupsVisited = 3;
    st.ops.ddaSteps = 7;
    st.reads[int(Region::HashTable)] = 3;
    return st;
}

// Every figure a round number, so the expected sums are exact.
const std::vector<std::string> kFigures = {
    "energy.core.pj_ray_setup=50",
    "energy.core.pj_node=5",
    "energy.core.pj_leaf=1",
    "energy.core.pj_triangle=100",
    "energy.core.pj_push=2",
    "energy.core.pj_pop=3",
    "energy.grug_unit.pj_hash=4",
    "energy.grug_unit.pj_dda_init=16",
    "energy.grug_unit.pj_dda_step=2",
    "energy.grug_unit.pj_done_check=1",
    "energy.table_memory.pj_per_read=20",
    "energy.done_buffer.pj_per_access=8",
};

} // namespace

TEST(Energy, OnChipIsTheSumOfCountsTimesPicojoules)
{
    const Params p = params(kFigures);
    const OnChipEnergy e = onChipEnergy(p, tinyGrug(), 1 << 20);
    EXPECT_DOUBLE_EQ(e.corePj(), 2 * 50 + 10 * 5 + 3 * 1 + 4 * 100 + 2 * 2 + 1 * 3);
    EXPECT_DOUBLE_EQ(e.grugUnitPj(), 3 * 4 + 3 * 16 + 7 * 2 + 0 + 3 * 1);
    EXPECT_EQ(e.tableMemory.count, 3u);
    EXPECT_DOUBLE_EQ(e.tableMemory.pj(), 3 * 20);
    EXPECT_DOUBLE_EQ(e.doneBuffer.pj(), 3 * 8);
    EXPECT_EQ(e.cache.count, 0u);
    EXPECT_DOUBLE_EQ(e.totalPj(), 560 + 77 + 60 + 24);

    // The JSON says the same, per ray and in Mrays/J (functional: no DRAM reads counted here).
    const nlohmann::json j = energyJson(p, tinyGrug(), 1 << 20, nullptr);
    EXPECT_DOUBLE_EQ(j["on_chip_pj"].get<double>(), 721);
    EXPECT_DOUBLE_EQ(j["per_ray_pj"]["on_chip"].get<double>(), 721 / 2.0);
    EXPECT_DOUBLE_EQ(j["components"]["dram"]["total_pj"].get<double>(), 0);
    EXPECT_DOUBLE_EQ(j["mrays_per_joule"].get<double>(), 2 / 721.0 * 1e6);
    EXPECT_TRUE(j["average_power_mw"].is_null());
    EXPECT_NE(j["components"]["dram"]["note"].get<std::string>().find("no DRAM activate, refresh or standby"),
              std::string::npos);
}

TEST(Energy, DdaInitScalesWithNSquaredAndStepsWithN)
{
    std::vector<std::string> s = kFigures;
    s.push_back("build.grug.fixed_bits=12"); // half of reference_bits = 24
    const OnChipEnergy e = onChipEnergy(params(s), tinyGrug(), 1 << 20);
    EXPECT_DOUBLE_EQ(e.grugUnitPj(), 3 * 4 + 3 * 16 * 0.25 + 7 * 2 * 0.5 + 3 * 1);
}

// grug_unit.dda = "group": one closed-form exit per group instead of the cells; the
// unit keeps one stepper and gains the closed-form exit's arrays.
TEST(Energy, GroupDdaChargesGroupsAndAddsTheClosedFormArea)
{
    std::vector<std::string> s = kFigures;
    s.push_back("grug_unit.dda=group");
    s.push_back("energy.grug_unit.pj_dda_group=6");
    s.push_back("build.grug.fixed_bits=12"); // half of reference_bits: pj_dda_group scales with N
    const Params p = params(s);
    const OnChipEnergy e = onChipEnergy(p, tinyGrug(), 1 << 20);
    EXPECT_DOUBLE_EQ(e.grugUnitPj(), 3 * 4 + 3 * 16 * 0.25 + 0 + 3 * 6 * 0.5 + 3 * 1);

    const EnergyParams& ep = p.energy;
    const GrugUnitArea cell = grugUnitArea(ep, 16, 4, 6), group = grugUnitArea(ep, 16, 4, 6, true);
    EXPECT_EQ(group.adderCells, grugUnitArea(ep, 16, 1, 6).adderCells) << "one stepper, whatever steps per cycle";
    EXPECT_EQ(group.closedFormCells, (21u * 6 + 6) * 16);
    EXPECT_NEAR(group.um2, grugUnitArea(ep, 16, 1, 6).um2 + group.closedFormUm2, 1e-9);
    EXPECT_GT(cell.adderCells, group.adderCells);
}

TEST(Energy, TableInDramHasNoSramAccessesAndKdNoGrugArea)
{
    std::vector<std::string> s = kFigures;
    s.push_back("table_memory.organisation=dram");
    const Params p = params(s);
    const OnChipEnergy e = onChipEnergy(p, tinyGrug(), 1 << 20);
    EXPECT_EQ(e.tableMemory.count, 0u);
    EXPECT_DOUBLE_EQ(areaJson(p, tinyGrug(), 1 << 20)["table_memory"]["mm2"].get<double>(), 0);
    SchemeStats kd;
    kd.scheme = Scheme::Kd;
    EXPECT_DOUBLE_EQ(areaJson(params({}), kd, 1 << 20)["total_mm2"].get<double>(), 0);
}

TEST(Energy, SramRuleIsSquareRootOfCapacityWithPorts)
{
    const Params p = params({});
    // 1 MiB, 2 ports: 10 pJ x sqrt(1024 / 8) x 1.3.
    EXPECT_DOUBLE_EQ(sramAccessPj(p.energy, 1 << 20, 2), 10 * std::sqrt(128.0) * 1.3);
    EXPECT_DOUBLE_EQ(sramAccessPj(p.energy, 8 << 10, 1), 10);
    const OnChipEnergy e = onChipEnergy(p, tinyGrug(), 1 << 20); // the default: the rule at table_memory.ports = 2
    EXPECT_DOUBLE_EQ(e.tableMemory.pjEach, 10 * std::sqrt(128.0) * 1.3);
    // Done buffer 16 entries x 16 B = 256 B, one port.
    EXPECT_DOUBLE_EQ(e.doneBuffer.pjEach, 10 * std::sqrt(0.25 / 8));
    // Area: bits x 0.6 um^2 x (1 + 0.5) + 8 banks x 20000 um^2.
    EXPECT_DOUBLE_EQ(sramAreaUm2(p.energy, 1 << 20, 2, 8), 8388608 * 0.6 * 1.5 + 8 * 20000);
}

// N = 16 and 32, g = 6 (64 cells), one step per cycle: flip-flops 24N + 3g, adder
// cells 15N + 9N^2 + 64, um^2 = 2 (4.52 FF + 4.26 FA); closed-form exit (21g + 6)N cells.
TEST(Energy, GrugUnitAreaAtTwoWidths)
{
    const EnergyParams e = params({}).energy;
    const GrugUnitArea a16 = grugUnitArea(e, 16, 1, 6);
    EXPECT_EQ(a16.flipFlops, 402u);
    EXPECT_EQ(a16.adderCells, 2608u);
    EXPECT_NEAR(a16.um2, 2 * (402 * 4.52 + 2608 * 4.26), 1e-6);
    EXPECT_EQ(a16.closedFormCells, 2112u);
    EXPECT_NEAR(a16.closedFormUm2, 2 * 2112 * 4.26, 1e-6);
    const GrugUnitArea a32 = grugUnitArea(e, 32, 1, 6);
    EXPECT_EQ(a32.flipFlops, 786u);
    EXPECT_EQ(a32.adderCells, 9760u);
    EXPECT_NEAR(a32.um2, 2 * (786 * 4.52 + 9760 * 4.26), 1e-6);
    // Two steps per cycle: a second stepper, 15N more cells.
    EXPECT_EQ(grugUnitArea(e, 32, 2, 6).adderCells, 9760u + 15 * 32);

    // Through the config and stats.json's area block: 4 units.
    const Params p = params({"build.grug.fixed_bits=16"});
    SchemeStats g;
    g.scheme = Scheme::Grug;
    const nlohmann::json j = areaJson(p, g, 1 << 20);
    EXPECT_NEAR(j["grug_units"]["mm2_each"].get<double>(), 2 * (402 * 4.52 + 2608 * 4.26) * 1e-6, 1e-12);
    EXPECT_NEAR(j["grug_units"]["mm2"].get<double>(), 4 * 2 * (402 * 4.52 + 2608 * 4.26) * 1e-6, 1e-12);
    EXPECT_EQ(j["grug_units"]["count"].get<int>(), 4);
    // Done buffers: 16 entries x 16 B x 8 flip-flops x 4.52 um^2 x 2, each; the table 1 MiB SRAM.
    EXPECT_NEAR(j["done_buffers"]["mm2_each"].get<double>(), 2048 * 4.52 * 2 * 1e-6, 1e-12);
    EXPECT_NEAR(j["table_memory"]["mm2"].get<double>(), (8388608 * 0.6 * 1.5 + 8 * 20000) * 1e-6, 1e-9);
}

TEST(Energy, FunctionalDramCountsTheBurstsReadsCover)
{
    const Params p = params({"dram.burst_bytes=32"});
    SchemeStats st;
    st.scheme = Scheme::Kd;
    st.rays = 1;
    st.bursts[int(Region::Triangles)] = 5;
    st.bursts[int(Region::HashTable)] = 7; // in SRAM: not DRAM energy
    const nlohmann::json j = energyJson(p, st, 0, nullptr);
    const double each = 1.2 * (170 - 45) * 4 * 1.0 * 4; // VDD (IDD4R - IDD3N) tBurst devices, 1 ns clock
    EXPECT_EQ(j["components"]["dram"]["read_bursts"].get<uint64_t>(), 5u);
    EXPECT_NEAR(j["components"]["dram"]["read_pj"].get<double>(), 5 * each, 1e-9);

    const Params f = params({"dram.model=fixed", "dram.power.pj_per_byte=3"});
    st.bytes[int(Region::Triangles)] = 100;
    st.bytes[int(Region::HashTable)] = 40;
    EXPECT_DOUBLE_EQ(energyJson(f, st, 0, nullptr)["components"]["dram"]["read_pj"].get<double>(), 300);
}

TEST(Energy, BadFiguresExitNamingTheKey)
{
    try {
        params({"energy.core.pj_node=-1"});
        FAIL() << "accepted a negative energy";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("energy.core.pj_node"), std::string::npos) << e.what();
    }
    try {
        params({"energy.technology=\"\""});
        FAIL() << "accepted an empty technology";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("energy.technology"), std::string::npos) << e.what();
    }
}

// Timed caches: accesses + fills of each level at the energy.sram rule for its
// capacity (one port), added to the on-chip total.
TEST(Energy, TimedCachesCostTheirAccessesAndFills)
{
    const Params p = params(kFigures);
    TimedReport timed;
    timed.simulatedNs = 1000.0;
    const auto cache = [](uint32_t sets, uint32_t ways, uint64_t accesses, uint64_t fills) {
        CacheReport c;
        c.sets = sets;
        c.ways = ways;
        c.lineBytes = 64;
        c.accesses = accesses;
        c.fills = fills;
        return c;
    };
    timed.caches = CachesReport{cache(64, 4, 100, 10), cache(512, 16, 10, 4), std::nullopt};
    const nlohmann::json j = energyJson(p, tinyGrug(), 1 << 20, &timed);
    const double l1 = 110 * sramAccessPj(p.energy, 16 << 10, 1), l2 = 14 * sramAccessPj(p.energy, 512 << 10, 1);
    EXPECT_DOUBLE_EQ(l1, 110 * 10 * std::sqrt(2.0));
    EXPECT_DOUBLE_EQ(j["components"]["cache"]["pj"].get<double>(), l1 + l2);
    EXPECT_EQ(j["components"]["cache"]["count"].get<uint64_t>(), 124u);
    EXPECT_DOUBLE_EQ(j["on_chip_pj"].get<double>(), 721 + l1 + l2);
    EXPECT_DOUBLE_EQ(j["per_ray_pj"]["cache"].get<double>(), (l1 + l2) / 2);
    const nlohmann::json functional = energyJson(p, tinyGrug(), 1 << 20, nullptr);
    EXPECT_DOUBLE_EQ(functional["components"]["cache"]["pj"].get<double>(), 0);
}

// Cache area (issue 17): each enabled level's data array by the SRAM area rule,
// bytes x 8 x um2_per_bit + one bank, one port; an L1 per core; the table cache only for
// GrUG's table in DRAM; all of it in total_mm2 of both schemes (kd: L1 and L2).
TEST(Energy, CacheAreaIsTheSramRuleAtEachCapacity)
{
    const std::vector<std::string> s = {
        "core.count=4",          "area.sram.um2_per_bit=0.5",      "area.sram.bank_um2=1000",
        "cache.l1.enabled=true", "cache.l1.size_kib=16",           "cache.l2.enabled=true",
        "cache.l2.size_kib=512", "table_memory.organisation=dram", "table_memory.cache_kib=64"};
    const Params p = params(s);
    // um^2: L1 16 KiB = 131072 bits x 0.5 + 1000 = 66536; L2 512 KiB = 2097152 + 1000; table cache 64 KiB = 262144 +
    // 1000.
    const double l1 = 66536e-6, l2 = 2098152e-6, tc = 263144e-6;
    const nlohmann::json g = areaJson(p, tinyGrug(), 1 << 20);
    EXPECT_DOUBLE_EQ(g["cache"]["levels"]["l1"]["mm2_each"].get<double>(), l1);
    EXPECT_EQ(g["cache"]["levels"]["l1"]["count"].get<int>(), 4);
    EXPECT_DOUBLE_EQ(g["cache"]["levels"]["l2"]["mm2"].get<double>(), l2);
    EXPECT_DOUBLE_EQ(g["cache"]["levels"]["table_cache"]["mm2"].get<double>(), tc);
    EXPECT_DOUBLE_EQ(g["cache"]["mm2"].get<double>(), 4 * l1 + l2 + tc);
    const double grugLogic = g["grug_units"]["mm2"].get<double>() + g["done_buffers"]["mm2"].get<double>();
    EXPECT_DOUBLE_EQ(g["total_mm2"].get<double>(), grugLogic + 4 * l1 + l2 + tc);
    SchemeStats kd;
    kd.scheme = Scheme::Kd;
    const nlohmann::json k = areaJson(p, kd, 1 << 20);
    EXPECT_FALSE(k["cache"]["levels"].contains("table_cache"));
    EXPECT_DOUBLE_EQ(k["total_mm2"].get<double>(), 4 * l1 + l2);
    // Caches off: no cache area.
    EXPECT_DOUBLE_EQ(areaJson(params({}), tinyGrug(), 1 << 20)["cache"]["mm2"].get<double>(), 0);
}
