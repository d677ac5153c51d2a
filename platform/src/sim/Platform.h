// Elaboration: one machine per scheme, built from a TimedSpec. The machines of
// different schemes share nothing and run side by side in one SystemC kernel.
//   cores[i].iSocket        -> interconnect.tSocket[i]
//   cores[i].grug.tableSocket -> table.tSocket[i]            (GrUG only)
//   table.iSocket           -> interconnect.tSocket[cores]   (GrUG, table in DRAM)
//   interconnect.iSocket    -> dram.tSocket
// With caches (each optional): cores[i] -> l1[i] -> interconnect; interconnect -> l2
// -> dram; table -> table_cache -> interconnect.
// Modules a run does not need (the table memory and GrUG units for kd) are not
// instantiated.
#pragma once

#include <memory>
#include <vector>

#include "Cache.h"
#include "Core.h"
#include "Dram.h"
#include "FunctionalRun.h"
#include "Interconnect.h"
#include "RunObserver.h"
#include "TableMemory.h"
#include "TimedReport.h"

namespace grug {

// An optional cache of the machine (CacheModel's geometry; hit latency in ps).
struct CacheSpec {
    bool enabled = false;
    CacheGeometry geometry;
};

struct TimedSpec {
    TimedMode mode = TimedMode::At;
    uint64_t quantumPs = 100000;
    bool ltContention = true;
    uint32_t cores = 4;
    CoreTiming timing;
    InterconnectConfig noc;
    TableMemoryConfig table;
    CacheSpec l1, l2, tableCache; // per-core L1, shared L2, table cache (table in DRAM only)
    DramConfig dram;
    uint64_t windowPs = 1000000;
    uint64_t maxWindows = 0; // 0 = unbounded; else the run stops (InputError) past maxWindows * windowPs
    // Traces and progress.
    TraceWindowSpec trace;             // Chrome trace-event JSON
    std::string vcdPath;               // "" = no VCD
    uint64_t vcdMaxBytes = UINT64_MAX; // the VCD stops there (VcdBound)
    double vcdMaxMb = 0;               // the same, as configured (for the warning)
    std::string dramTracePath;         // trace.dram; "" = off (see dramTracePathFor)
    uint64_t dramTraceMaxBytes = 0;
    bool quiet = false;
    double progressIntervalS = 10.0; // progress lines on a non-terminal stderr; 0 = none
    bool progressLines = false;      // lines even on a terminal (schemes simulated at once share it)
};

class SchemeMachine : public sc_core::sc_module {
public:
    SchemeMachine(const sc_core::sc_module_name& name, Scheme scheme, const TimedSpec& spec, const MemoryImage& img,
                  std::vector<RayJob> jobs, const SecondaryRays* secondary);
    Scheme scheme() const { return m_scheme; }
    const std::vector<RayResult>& results() const { return m_source.results(); }
    const std::vector<RayJob>& jobs() const { return m_source.jobs(); }
    // The jobs, moved out once the run is over and reported (jobs() is empty then).
    std::vector<RayJob> takeJobs() { return m_source.takeJobs(); }
    bool allRaysFinished() const { return m_source.exhausted(); }
    size_t raysDone() const { return m_source.done(); }
    size_t raysKnown() const { return m_source.size(); } // so far: secondary rays join as they are made
    // Functional figures (reads by region, ops, hits) summed over the cores.
    SchemeStats functionalStats() const;
    TimedReport report() const; // stats.json schemes.<s>.timed
    uint64_t endPs() const;
    void observe(EngineSink* sink);
    void traceVcd(sc_core::sc_trace_file* tf) const;
    Dram& dram() { return *m_dram; }

private:
    Scheme m_scheme;
    TimedSpec m_spec;
    RaySource m_source;
    std::vector<std::unique_ptr<Core>> m_cores;
    std::unique_ptr<Interconnect> m_noc;
    std::unique_ptr<TableMemory> m_table;
    std::unique_ptr<Dram> m_dram;
    std::vector<std::unique_ptr<Cache>> m_l1;
    std::unique_ptr<Cache> m_l2, m_tableCache;
    CachesReport cachesReport() const;
};

} // namespace grug
