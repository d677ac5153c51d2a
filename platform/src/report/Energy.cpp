// On-chip energy and area; see Energy.h and docs/ENERGY.md. The [energy] and [area]
// tables of the schema are read here (keep configs/README.md and base.toml in step).
#include "Energy.h"

#include <cmath>

#include "Config.h"
#include "DramEnergy.h"
#include "Params.h"

namespace grug {

EnergyParams EnergyParams::fromConfig(Config& c)
{
    EnergyParams e;
    auto pj = [&c](const std::string& key, double def, const char* doc) { return c.getDouble(key, def, 0, 1e9, doc); };
    e.technology = c.getString("energy.technology", e.technology,
                               "Label of the process node the energy.* and area.* figures are for (reported in "
                               "stats.json); it rescales nothing: replace the figures with the node.");
    if (e.technology.empty()) c.fail("energy.technology", "must not be empty");
    e.sramRefPj = pj("energy.sram.ref_pj_per_access", e.sramRefPj,
                     "SRAM capacity rule: pJ per access of an array of ref_kib KiB (one port); CACTI-class.");
    e.sramRefKib =
        c.getDouble("energy.sram.ref_kib", e.sramRefKib, 0.001, 1e9, "SRAM capacity rule: the reference array's KiB.");
    e.sramPortEnergyFactor = c.getDouble("energy.sram.port_factor", e.sramPortEnergyFactor, 0, 100,
                                         "SRAM access energy grows by this fraction per port beyond the first.");
    e.tablePjPerRead =
        pj("energy.table_memory.pj_per_read", e.tablePjPerRead,
           "pJ per table-memory (SRAM) read; 0 = the energy.sram rule at the hash table's size and ports.");
    e.doneBufferPjPerAccess = pj("energy.done_buffer.pj_per_access", e.doneBufferPjPerAccess,
                                 "pJ per done-buffer access (one per group decision); 0 = the energy.sram rule at "
                                 "its size (capacity x entry_bytes, one port).");
    e.doneBufferEntryBytes =
        uint32_t(c.getInt("energy.done_buffer.entry_bytes", e.doneBufferEntryBytes, 1, 4096,
                          "Bytes of one done-buffer entry (ray, group, hit and exit parameters)."));
    e.pjRaySetup =
        pj("energy.core.pj_ray_setup", e.pjRaySetup, "pJ to set up a ray (3 reciprocals, clip to the scene box).");
    e.pjNode = pj("energy.core.pj_node", e.pjNode,
                  "pJ per node step (a kd or subtree node decoded: split distance, compares).");
    e.pjLeaf =
        pj("energy.core.pj_leaf", e.pjLeaf, "pJ per leaf step, beyond its node step (the triangle-list header).");
    e.pjTriangle = pj("energy.core.pj_triangle", e.pjTriangle,
                      "pJ per watertight ray/triangle test (about 18 float mul, 28 add).");
    e.pjPush = pj("energy.core.pj_push", e.pjPush, "pJ per traversal-stack push (a small register-file write).");
    e.pjPop = pj("energy.core.pj_pop", e.pjPop, "pJ per traversal-stack pop (a small register-file read).");
    e.pjHash = pj("energy.grug_unit.pj_hash", e.pjHash, "pJ per hash (cell index to table address), any N.");
    e.pjDdaInit = pj("energy.grug_unit.pj_dda_init", e.pjDdaInit,
                     "pJ per DDA init (once per group: the tmax/delta products) at reference_bits; scales with N^2.");
    e.pjDdaStep = pj("energy.grug_unit.pj_dda_step", e.pjDdaStep,
                     "pJ per DDA cell step at reference_bits (3-way minimum and add of 3N bits); scales with N.");
    e.pjDdaGroup = pj("energy.grug_unit.pj_dda_group", e.pjDdaGroup,
                      "pJ per group crossed with grug_unit.dda = \"group\" (the closed-form exit's multipliers and "
                      "dividers) at reference_bits; scales with N.");
    e.pjDoneCheck = pj("energy.grug_unit.pj_done_check", e.pjDoneCheck,
                       "pJ per done-buffer decision (hit parameter against the exit).");
    e.referenceBits = int(c.getInt("energy.grug_unit.reference_bits", e.referenceBits, 1, 64,
                                   "Fixed-point width N at which pj_dda_init and pj_dda_step are given."));
    e.sramUm2PerBit = c.getDouble("area.sram.um2_per_bit", e.sramUm2PerBit, 0, 1e6,
                                  "SRAM area per bit (cell and array periphery), um^2, one port; CACTI-class.");
    e.sramPortAreaFactor = c.getDouble("area.sram.port_factor", e.sramPortAreaFactor, 0, 100,
                                       "SRAM area grows by this fraction per port beyond the first.");
    e.sramBankUm2 = c.getDouble("area.sram.bank_um2", e.sramBankUm2, 0, 1e12,
                                "Area per SRAM bank (decoders, sense amps, muxes), um^2.");
    e.tableAreaMm2 =
        c.getDouble("area.table_memory.mm2", e.tableAreaMm2, 0, 1e6,
                    "Table-memory (SRAM) area, mm^2; 0 = the area.sram rule at its size, ports and banks.");
    e.flipFlopUm2 =
        c.getDouble("area.logic.flip_flop_um2", e.flipFlopUm2, 0, 1e6, "Area of one flip-flop (register bit), um^2.");
    e.fullAdderUm2 =
        c.getDouble("area.logic.full_adder_um2", e.fullAdderUm2, 0, 1e6,
                    "Area of one full-adder cell (adders, comparators, multiplier and divider arrays), um^2.");
    e.logicOverhead = c.getDouble("area.logic.overhead", e.logicOverhead, 1, 100,
                                  "Factor on cell area for placement density, wiring and control.");
    return e;
}

double sramAccessPj(const EnergyParams& e, uint64_t bytes, int ports)
{
    if (bytes == 0) return 0;
    const double kib = double(bytes) / 1024.0;
    return e.sramRefPj * std::sqrt(kib / e.sramRefKib) * (1.0 + e.sramPortEnergyFactor * double(ports - 1));
}

double sramAreaUm2(const EnergyParams& e, uint64_t bytes, int ports, uint32_t banks)
{
    if (bytes == 0) return 0;
    return double(bytes) * 8.0 * e.sramUm2PerBit * (1.0 + e.sramPortAreaFactor * double(ports - 1)) +
           double(banks) * e.sramBankUm2;
}

double OnChipEnergy::corePj() const
{
    double s = 0;
    for (const EnergyRow& r : core) s += r.pj();
    return s;
}

double OnChipEnergy::grugUnitPj() const
{
    double s = 0;
    for (const EnergyRow& r : grugUnit) s += r.pj();
    return s;
}

double OnChipEnergy::totalPj() const
{
    return corePj() + grugUnitPj() + tableMemory.pj() + doneBuffer.pj() + cache.pj();
}

namespace {

bool tableInSram(const Params& p)
{
    return !p.table.inDram;
}

uint64_t doneBufferBytes(const Params& p)
{
    return uint64_t(p.grugUnit.doneBufferCapacity) * p.energy.doneBufferEntryBytes;
}

double tableReadPj(const Params& p, uint64_t tableBytes)
{
    if (!tableInSram(p)) return 0;
    return p.energy.tablePjPerRead > 0 ? p.energy.tablePjPerRead : sramAccessPj(p.energy, tableBytes, p.table.ports);
}

double doneBufferPj(const Params& p)
{
    return p.energy.doneBufferPjPerAccess > 0 ? p.energy.doneBufferPjPerAccess
                                              : sramAccessPj(p.energy, doneBufferBytes(p), 1);
}

} // namespace

OnChipEnergy onChipEnergy(const Params& p, const SchemeStats& st, uint64_t tableBytes)
{
    const EnergyParams& e = p.energy;
    const OpCounts& o = st.ops;
    const double n = double(p.grugBuild.fixedBits) / double(e.referenceBits);
    OnChipEnergy r;
    r.core = {{"ray_setup", st.rays, e.pjRaySetup}, {"node", o.nodeVisits, e.pjNode},
              {"leaf", o.leafVisits, e.pjLeaf},     {"triangle", o.triTests, e.pjTriangle},
              {"push", o.pushes, e.pjPush},         {"pop", o.pops, e.pjPop}};
    // The DDA is set up once per group; it then steps cell by cell (grug_unit.dda =
    // "cell") or finds the exit in closed form once per group ("group"). The done
    // buffer decides once per group.
    const bool group = p.grugUnit.ddaGroup;
    r.grugUnit = {{"hash", o.hashLookups, e.pjHash},
                  {"dda_init", o.groupsVisited, e.pjDdaInit * n * n},
                  {"dda_step", group ? 0 : o.ddaSteps, e.pjDdaStep * n},
                  {"dda_group", group ? o.groupsVisited : 0, e.pjDdaGroup * n},
                  {"done_check", o.groupsVisited, e.pjDoneCheck}};
    uint64_t tableReads = 0; // every level of the table's encoding
    for (int i = 0; i < kRegionCount; ++i)
        if (isTableRegion(Region(i))) tableReads += st.reads[size_t(i)];
    r.tableMemory = {"table_memory", tableInSram(p) ? tableReads : 0, tableReadPj(p, tableBytes)};
    r.doneBuffer = {"done_buffer", o.groupsVisited, doneBufferPj(p)};
    r.cache = {"cache", 0, 0}; // from the counts alone: none (timed caches: energyJson, from their report)
    return r;
}

GrugUnitArea grugUnitArea(const EnergyParams& e, int fixedBits, int stepsPerCycle, int log2Cells, bool groupDda)
{
    // The group mode needs one stepper's adders (the registers' update at the exit),
    // whatever dda_steps_per_cycle says, and the closed-form exit's arrays.
    const uint64_t N = uint64_t(fixedBits), S = groupDda ? 1 : uint64_t(stepsPerCycle), g = uint64_t(log2Cells);
    GrugUnitArea a;
    // Width study (docs/width-study.md): registers 3 positions and 3 directions of N bits,
    // 3 tmax and 3 delta of 3N bits = 24N; the cell index 3g bits.
    a.flipFlops = 24 * N + 3 * g;
    // Per stepper: 2 comparators and 3 adders of 3N bits (15N cells), S steppers;
    // init: 3 multipliers N x N and 3 of N x 2N (9N^2 cells); hash: a 32-bit address
    // adder; done check: a 32-bit comparator.
    a.adderCells = S * 15 * N + 9 * N * N + 32 + 32;
    // Closed-form exit (IntegerDda::runToExit): 5 multipliers g x 3N (crossings times
    // delta) and 2 array dividers of 3N bits with (g + 1)-bit quotients.
    a.closedFormCells = 15 * g * N + 6 * (g + 1) * N;
    a.closedFormUm2 = e.logicOverhead * double(a.closedFormCells) * e.fullAdderUm2;
    a.um2 = e.logicOverhead * (double(a.flipFlops) * e.flipFlopUm2 + double(a.adderCells) * e.fullAdderUm2) +
            (groupDda ? a.closedFormUm2 : 0.0);
    return a;
}

namespace {

EnergyOpsReport opsReport(const std::vector<EnergyRow>& rows, double total)
{
    EnergyOpsReport r;
    r.totalPj = total;
    for (const EnergyRow& row : rows) r.ops[row.name] = {row.count, row.pjEach, row.pj()};
    return r;
}

EnergyAccessReport accessReport(const EnergyRow& r)
{
    return {r.count, r.pjEach, r.pj(), std::nullopt, std::nullopt};
}

// What a functional run's counts support: read bursts (banked) or bytes (fixed), of
// the regions that live in DRAM.
EnergyDramReport functionalDram(const Params& p, const SchemeStats& st)
{
    uint64_t bursts = 0, bytes = 0;
    for (int i = 0; i < kRegionCount; ++i) {
        if (isTableRegion(Region(i)) && tableInSram(p)) continue;
        bursts += st.bursts[size_t(i)];
        bytes += st.bytes[size_t(i)];
    }
    EnergyDramReport r;
    if (p.dram.model == DramModelKind::Fixed) {
        r.readBytes = bytes;
        r.readPj = double(bytes) * p.dram.power.pjPerByte;
        r.method = "functional, fixed model: bytes read x dram.power.pj_per_byte";
    } else {
        const double each = dramReadBurstPj(p.dram.power, p.dram.toConfig());
        r.readBursts = bursts;
        r.pjPerBurst = each;
        r.readPj = double(bursts) * each;
        r.method = "functional: read bursts x read-burst energy only";
    }
    r.totalPj = r.readPj;
    r.note = "functional mode has no timing and no bank state: no DRAM activate, refresh or standby energy "
             "(run lt or at for them)";
    return r;
}

EnergyDramReport timedDram(const TimedReport& timed)
{
    const DramEnergyReport& d = timed.dram.energy;
    EnergyDramReport r;
    r.activatePj = d.activatePj;
    r.readPj = d.readPj;
    r.refreshPj = d.refreshPj;
    r.activeStandbyPj = d.activeStandbyPj;
    r.prechargedStandbyPj = d.prechargedStandbyPj;
    r.totalPj = d.totalPj;
    r.method = d.method;
    return r;
}

// The caches of a timed run, from their own counts (caches.* in the timed report):
// every access reads the tag and data arrays and every fill writes a line, at the
// energy.sram rule for the cache's capacity, one port. Functional runs model no caches.
EnergyCacheReport cacheEnergy(const EnergyParams& e, const TimedReport* timed)
{
    EnergyCacheReport r;
    if (!timed || !timed->caches) {
        r.pjEach = 0.0;
        r.note = "no cache in this run (caches are modelled in lt and at, when on)";
        return r;
    }
    r.levels.emplace();
    for (const auto& [name, c] : timed->caches->levels()) {
        const uint64_t bytes = c->capacityBytes();
        const uint64_t n = c->accesses + c->fills;
        const double each = sramAccessPj(e, bytes, 1);
        (*r.levels)[name] = {n, each, double(n) * each, bytes};
        r.count += n;
        r.pj += double(n) * each;
    }
    r.note = "accesses + fills of each cache (one port each; an L1's capacity is one core's), the energy.sram rule";
    return r;
}

} // namespace

EnergyReport energyReport(const Params& p, const SchemeStats& st, uint64_t tableBytes, const TimedReport* timed)
{
    const OnChipEnergy e = onChipEnergy(p, st, tableBytes);
    EnergyReport r;
    EnergyComponentsReport& c = r.components;
    c.dram = timed ? timedDram(*timed) : functionalDram(p, st);
    const double dramPj = c.dram.totalPj;
    c.cache = cacheEnergy(p.energy, timed);
    const double cachePj = c.cache.pj;
    const double onChip = e.totalPj() + cachePj, total = onChip + dramPj;
    c.tableMemory = accessReport(e.tableMemory);
    c.tableMemory.organisation = tableInSram(p) ? "sram" : "dram";
    if (!tableInSram(p)) c.tableMemory.note = "the table lives in DRAM: its reads are DRAM energy";
    c.core = opsReport(e.core, e.corePj());
    c.grugUnit = opsReport(e.grugUnit, e.grugUnitPj());
    c.doneBuffer = accessReport(e.doneBuffer);
    const double perRay = st.rays ? 1.0 / double(st.rays) : 0.0;
    r.technology = p.energy.technology;
    r.note = "on-chip figures are CACTI-class estimates from the energy.* keys (docs/ENERGY.md); static "
             "(leakage) power is not modelled";
    r.onChipPj = onChip;
    r.totalPj = total;
    r.perRayPj = {e.corePj() * perRay,
                  e.grugUnitPj() * perRay,
                  e.tableMemory.pj() * perRay,
                  e.doneBuffer.pj() * perRay,
                  cachePj * perRay,
                  dramPj * perRay,
                  onChip * perRay,
                  total * perRay};
    r.mraysPerJoule = total > 0 ? double(st.rays) / total * 1e6 : 0.0;
    if (timed) {
        const double ns = timed->simulatedNs; // pJ / ns = mW
        r.averagePowerMw =
            PowerReport{ns > 0 ? onChip / ns : 0.0, ns > 0 ? dramPj / ns : 0.0, ns > 0 ? total / ns : 0.0};
    } else {
        r.powerNote = "functional mode has no simulated time: no average power";
    }
    return r;
}

nlohmann::json energyJson(const Params& p, const SchemeStats& st, uint64_t tableBytes, const TimedReport* timed)
{
    return stats::toJson(energyReport(p, st, tableBytes, timed));
}

AreaReport areaReport(const Params& p, const SchemeStats& st, uint64_t tableBytes)
{
    const EnergyParams& e = p.energy;
    const bool grug = st.scheme == Scheme::Grug;
    const double mm2 = 1e-6;
    const int units = p.core.count;
    const bool groupDda = p.grugUnit.ddaGroup;
    const GrugUnitArea u =
        grugUnitArea(e, p.grugBuild.fixedBits, int(p.grugUnit.ddaStepsPerCycle), p.grugBuild.log2Cells, groupDda);
    const double unitMm2 = grug ? u.um2 * mm2 : 0.0;
    // The done buffer is a small register file: flip-flops.
    const double doneMm2 = grug ? double(doneBufferBytes(p)) * 8.0 * e.flipFlopUm2 * e.logicOverhead * mm2 : 0.0;
    double tableMm2 = 0;
    if (grug && tableInSram(p))
        tableMm2 = e.tableAreaMm2 > 0 ? e.tableAreaMm2 : sramAreaUm2(e, tableBytes, p.table.ports, p.table.banks) * mm2;
    // Caches (when on): each data array by the SRAM area rule at its capacity, one port and
    // one bank, as the energy rule sees it (tags and MSHRs are not counted). L1 and L2 serve
    // either scheme; the table cache only GrUG's table in DRAM.
    AreaReport r;
    AreaCacheReport& cache = r.cache;
    const auto level = [&](const char* name, bool on, int count, uint64_t bytes) {
        if (!on || bytes == 0) return;
        const double each = sramAreaUm2(e, bytes, 1, 1) * mm2;
        cache.levels[name] = {count, double(bytes) / 1024.0, each, each * count};
        cache.mm2 += each * count;
    };
    level("l1", p.l1.enabled, units, uint64_t(p.l1.sizeKib) * 1024);
    level("l2", p.l2.enabled, 1, uint64_t(p.l2.sizeKib) * 1024);
    level("table_cache", grug && !tableInSram(p), 1, uint64_t(p.table.cacheKib) * 1024);
    cache.note = cache.levels.empty() ? "no cache in this configuration"
                                      : "data arrays by the area.sram rule at each capacity, one port, one bank (tags "
                                        "and MSHRs not counted); an L1 per core";
    r.technology = e.technology;
    r.note = "the GrUG hardware a scheme uses, CACTI-class (docs/ENERGY.md); the cores' own area is not "
             "modelled (the same in both schemes)";
    r.grugUnits = {grug ? units : 0,
                   unitMm2,
                   unitMm2 * units,
                   grug ? u.flipFlops : 0,
                   grug ? u.adderCells : 0,
                   grug ? u.closedFormUm2 * mm2 : 0.0,
                   groupDda ? "in mm2: grug_unit.dda = group computes each exit in closed form"
                            : "not in mm2: what grug_unit.dda = group would add to each unit"};
    r.doneBuffers = {grug ? units : 0, doneMm2, doneMm2 * units};
    r.tableMemory = {tableMm2};
    r.totalMm2 = unitMm2 * units + doneMm2 * units + tableMm2 + cache.mm2;
    return r;
}

nlohmann::json areaJson(const Params& p, const SchemeStats& st, uint64_t tableBytes)
{
    return stats::toJson(areaReport(p, st, tableBytes));
}

} // namespace grug
