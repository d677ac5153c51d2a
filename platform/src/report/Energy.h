// On-chip energy and area (docs/ENERGY.md): per-operation energies of the core and
// the GrUG unit, per-access energies of the table memory and the done buffer from a
// CACTI-class capacity rule, and the GrUG unit's area from the width study's datapath
// proxy. Every figure is a config key (energy.*, area.*); counts come from the
// kernels' OpCounts and the reads per region, which are the same in every mode, so a
// functional run's on-chip energy equals an AT run's on the same rays. No SystemC.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "FunctionalRun.h"
#include "Params.h"
#include "SchemeReport.h"
#include "TimedReport.h"

namespace grug {

// pJ per access of an SRAM of `bytes` with `ports` ports, by the capacity rule.
double sramAccessPj(const EnergyParams& e, uint64_t bytes, int ports);
// um^2 of an SRAM of `bytes`, `ports` ports, `banks` banks.
double sramAreaUm2(const EnergyParams& e, uint64_t bytes, int ports, uint32_t banks);

// One counted operation or access: count x pJ each.
struct EnergyRow {
    std::string name;
    uint64_t count = 0;
    double pjEach = 0;
    double pj() const { return double(count) * pjEach; }
};

struct OnChipEnergy {
    std::vector<EnergyRow> core, grugUnit;
    EnergyRow tableMemory{"table_memory"}, doneBuffer{"done_buffer"}, cache{"cache"};
    double corePj() const;
    double grugUnitPj() const;
    double totalPj() const;
};

// The on-chip energy of one scheme's counts. tableBytes: the hash table's size.
OnChipEnergy onChipEnergy(const Params& p, const SchemeStats& st, uint64_t tableBytes);

// The GrUG unit's logic, from the width study's proxy (docs/ENERGY.md): N = fixed bits,
// S = DDA steps per cycle, g = log2(grid cells).
struct GrugUnitArea {
    uint64_t flipFlops = 0, adderCells = 0; // the unit as the timed model runs it
    uint64_t closedFormCells = 0;           // what a closed-form (group) exit would add
    double um2 = 0, closedFormUm2 = 0;
};
// groupDda: grug_unit.dda = "group" (one stepper, plus the closed-form exit's arrays).
GrugUnitArea grugUnitArea(const EnergyParams& e, int fixedBits, int stepsPerCycle, int log2Cells,
                          bool groupDda = false);

// stats.json schemes.<s>.energy: components, totals, per ray, Mrays/J and (timed)
// average power. `timed` is the scheme's timed report (null in functional mode): its
// dram.energy is the DRAM component; functional runs count DRAM read bursts only.
EnergyReport energyReport(const Params& p, const SchemeStats& st, uint64_t tableBytes, const TimedReport* timed);
nlohmann::json energyJson(const Params& p, const SchemeStats& st, uint64_t tableBytes, const TimedReport* timed);
// stats.json schemes.<s>.area: the GrUG hardware a scheme uses (none for kd).
AreaReport areaReport(const Params& p, const SchemeStats& st, uint64_t tableBytes);
nlohmann::json areaJson(const Params& p, const SchemeStats& st, uint64_t tableBytes); // its JSON

} // namespace grug
