// The timing of one core and its GrUG unit, as data (no SystemC): which ray slot
// issues which memory request when, given when earlier responses arrived. The
// SystemC core models (AT and LT) only move requests and responses; every timing
// rule of the core and of the GrUG unit's hash, DDA and done buffer lives here, so
// both modes apply the same rules and differ only in how memory answers.
//
// Rules (all times in picoseconds):
//  * A core has `raysInFlight` slots, each running one ray's kernel (step machine),
//    and one ALU shared by its slots. The compute a kernel does between two reads
//    (its OpCounts delta) costs cycles on the ALU: node, leaf, triangle, push, pop.
//  * A new ray costs cyclesRaySetup on the ALU; a GrUG ray also passes hash init and
//    the hash function (GrUG-unit latency) before its first table read.
//  * When a GrUG group record arrives, the DDA starts on the unit's DDA (one per
//    unit, so groups of different rays queue for it) and runs ddaInit + steps /
//    stepsPerCycle cycles, concurrently with the subtree walk on the core.
//  * The done buffer decides when both the walk (core) and the DDA are finished:
//    +doneCycles; a ray that continues is re-hashed (+rehashCycles) and issues its
//    next table read. The done buffer holds one entry per ray in the GrUG pipeline,
//    from its first hash to its retirement, so a core runs at most
//    min(raysInFlight, doneBufferCapacity) GrUG rays at once.
//  * Overlap: per group, the DDA's busy interval against the walk's interval:
//    hidden = their intersection, exposed = DDA time after the walk ended.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <array>
#include <vector>

#include "Calendar.h"
#include "CoreConfig.h"
#include "GrugUnitConfig.h"
#include "Kernel.h"
#include "rays/RayJobs.h"

namespace grug {

// The core's timing and its GrUG unit's ([core] and [grug_unit], each declared
// once in its own struct), on the core's clock.
struct CoreTiming : CoreConfig, GrugUnitConfig {
    uint64_t corePeriodPs = 1000;
    bool grug = false; // the core traces GrUG rays (its unit is used)
};

struct RayResult {
    Hit hit;
    uint64_t startPs = 0, endPs = 0;
    uint32_t reads = 0;
    uint32_t traversalReads = 0; // excluding triangle reads, as the paper counts
    uint64_t bytes = 0;
};

// The shared work queue of a machine: ray jobs handed to cores in request order.
// A finished job's children (secondary rays, when the scene calls for them) join
// the queue, and idle cores are woken to take them.
class RaySource {
public:
    RaySource(std::vector<RayJob> jobs, const SecondaryRays* secondary)
        : m_jobs(std::move(jobs)), m_results(m_jobs.size()), m_secondary(secondary)
    {
    }
    bool next(uint32_t& index)
    {
        if (m_next >= m_jobs.size()) return false;
        index = uint32_t(m_next++);
        return true;
    }
    const RayJob& job(uint32_t i) const { return m_jobs[i]; }
    size_t size() const { return m_jobs.size(); }
    // Job i finished at timePs: record it, spawn its children, wake the listeners.
    void finished(uint32_t i, const RayResult& r, uint64_t timePs)
    {
        m_results[i] = r;
        ++m_done;
        if (m_secondary) {
            m_scratch.clear();
            m_secondary->spawn(m_jobs[i], r.hit, m_scratch);
            m_jobs.insert(m_jobs.end(), m_scratch.begin(), m_scratch.end());
            m_results.resize(m_jobs.size());
        }
        if (!m_scratch.empty() || exhausted())
            for (auto& f : m_listeners) f(timePs);
    }
    bool exhausted() const { return m_next == m_jobs.size() && m_done == m_jobs.size(); }
    size_t done() const { return m_done; }
    void onMore(std::function<void(uint64_t)> f) { m_listeners.push_back(std::move(f)); }
    const std::vector<RayJob>& jobs() const { return m_jobs; }
    const std::vector<RayResult>& results() const { return m_results; }
    // Moves the jobs out after the run (jobs() is empty then; results() stays).
    std::vector<RayJob> takeJobs() { return std::move(m_jobs); }

private:
    std::vector<RayJob> m_jobs;
    std::vector<RayResult> m_results;
    const SecondaryRays* m_secondary;
    std::vector<RayJob> m_scratch;
    std::vector<std::function<void(uint64_t)>> m_listeners;
    size_t m_next = 0, m_done = 0;
};

struct EngineStats {
    uint64_t rays = 0;
    uint64_t aluBusyPs = 0;
    uint64_t ddaBusyPs = 0, ddaHiddenPs = 0, ddaExposedPs = 0;
    uint64_t groups = 0;
    uint64_t memWaitPs = 0; // issue -> response, summed over requests
    uint64_t requests = 0;
    std::array<uint64_t, kRegionCount> reads{};
    std::array<uint64_t, kRegionCount> bytes{};
    OpCounts ops;
    uint64_t lastFinishPs = 0;
};

// Observers of a core's activity: trace writers and progress bars. Called on the
// hot path only when installed.
class EngineSink {
public:
    virtual ~EngineSink() = default;
    virtual void memory(uint32_t core, uint32_t slot, uint32_t ray, const MemRequest& r, uint64_t issuePs,
                        uint64_t respPs) = 0;
    virtual void dda(uint32_t core, uint32_t ray, uint64_t startPs, uint64_t endPs) = 0;
    virtual void rayDone(uint32_t core, uint32_t slot, uint32_t ray, uint64_t startPs, uint64_t endPs, bool hit) = 0;
};

class CoreEngine {
public:
    using KernelFactory = std::function<std::unique_ptr<Kernel>()>;

    CoreEngine(const CoreTiming& t, const KernelFactory& make, RaySource& rays);

    struct Issue {
        uint32_t slot = 0;
        uint64_t timePs = 0;
        MemRequest req;
        bool table = false; // goes to the table memory through the GrUG unit
    };
    // Starts the slots at time 0.
    void begin();
    // The earliest request ready to issue, if any (it stays pending until issued()).
    bool peek(Issue& out) const;
    void issued(uint32_t slot);
    // A response for `slot` arrived at timePs with the requested bytes.
    void respond(uint32_t slot, uint64_t timePs, const uint8_t* data);
    bool finished() const { return m_active == 0; }
    // Nothing will start before nowPs any more: forget older ALU and DDA bookings.
    void prune(uint64_t nowPs);
    // New jobs arrived: idle slots take them, from timePs on.
    void wake(uint64_t timePs);
    void setSink(EngineSink* sink, uint32_t coreId)
    {
        m_sink = sink;
        m_coreId = coreId;
    }
    const EngineStats& stats() const { return m_stats; }

private:
    struct Slot {
        std::unique_ptr<Kernel> kernel;
        uint32_t ray = 0;
        bool busy = false;    // has a ray
        bool waiting = false; // a request is in flight
        uint64_t readyPs = 0; // when its next request may issue
        uint64_t issuePs = 0;
        OpCounts before;
        uint64_t rayStartPs = 0;
        uint32_t reads = 0, traversalReads = 0;
        uint64_t bytes = 0;
        // Current GrUG group.
        uint64_t ddaEndPs = 0, walkStartPs = 0, ddaStartPs = 0;
        bool inGroup = false;
    };
    void startRay(Slot& s, uint64_t nowPs);
    // respond()'s work; respond() then marks the slot.
    void supplied(Slot& s, uint64_t timePs, const uint8_t* data);
    // Keeps m_issueAt[slot] in step with the slot (after every change of busy, waiting or readyPs).
    void mark(const Slot& s);
    static constexpr uint64_t kNever = ~uint64_t(0);
    void finishRay(Slot& s, uint64_t nowPs);
    void complete(Slot& s, uint64_t nowPs); // records the ray's result (finishRay without the next start)
    uint64_t alu(uint64_t readyPs, uint64_t cycles);

    CoreTiming m_t;
    KernelFactory m_make;
    RaySource& m_rays;
    std::vector<Slot> m_slots;
    std::vector<uint64_t> m_issueAt; // per slot: readyPs when it may issue, else kNever (peek's scan)
    // The ALU and the DDA serve one thing at a time. Calendars, not "busy until": in
    // LT, responses (and so the compute they start) reach the engine in issue order,
    // not in time order; booked in time order (AT) a calendar is exactly busy-until.
    Calendar m_aluCal, m_ddaCal;
    uint32_t m_active = 0;
    EngineStats m_stats;
    EngineSink* m_sink = nullptr;
    uint32_t m_coreId = 0;
};

} // namespace grug
