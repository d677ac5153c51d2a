#include "CoreEngine.h"

#include <algorithm>

#include "geometry/Error.h"

namespace grug {

CoreEngine::CoreEngine(const CoreTiming& t, const KernelFactory& make, RaySource& rays)
    : m_t(t), m_make(make), m_rays(rays)
{
    uint32_t n = std::max<uint32_t>(1, t.raysInFlight);
    if (t.grug) n = std::min(n, std::max<uint32_t>(1, t.doneBufferCapacity));
    m_slots.resize(n);
    m_issueAt.assign(n, kNever);
    for (auto& s : m_slots) s.kernel = m_make();
}

void CoreEngine::mark(const Slot& s)
{
    m_issueAt[size_t(&s - m_slots.data())] = s.busy && !s.waiting ? s.readyPs : kNever;
}

uint64_t CoreEngine::alu(uint64_t readyPs, uint64_t cycles)
{
    if (cycles == 0) return readyPs;
    const uint64_t busy = cycles * m_t.corePeriodPs;
    const uint64_t start = m_aluCal.reserve(readyPs, busy);
    m_stats.aluBusyPs += busy;
    return start + busy;
}

void CoreEngine::prune(uint64_t nowPs)
{
    m_aluCal.prune(nowPs);
    m_ddaCal.prune(nowPs);
}

void CoreEngine::begin()
{
    for (auto& s : m_slots) startRay(s, 0);
}

void CoreEngine::startRay(Slot& s, uint64_t nowPs)
{
    // A ray that needs no read (it misses the scene's box) finishes at once and the
    // slot takes the next: a loop, not a recursion (a 1080p frame has runs of
    // hundreds of thousands of such rays).
    for (;;) {
        uint32_t index;
        if (!m_rays.next(index)) {
            if (s.busy) --m_active;
            s.busy = false;
            mark(s);
            return;
        }
        if (!s.busy) ++m_active;
        s.busy = true;
        s.waiting = false;
        s.ray = index;
        s.reads = 0;
        s.traversalReads = 0;
        s.bytes = 0;
        s.inGroup = false;
        s.rayStartPs = nowPs;
        const OpCounts prior = s.kernel->ops();
        const RayJob& job = m_rays.job(index);
        s.kernel->start(job.ray, job.query);
        const OpCounts& now = s.kernel->ops();
        m_stats.ops.hashLookups += now.hashLookups - prior.hashLookups;
        s.before = now;
        uint64_t ready = alu(nowPs, m_t.cyclesRaySetup);
        if (m_t.grug) ready += uint64_t(m_t.hashInitCycles + m_t.hashCycles) * m_t.corePeriodPs;
        s.readyPs = ready;
        if (!s.kernel->done()) return mark(s);
        complete(s, ready);
        nowPs = ready;
    }
}

void CoreEngine::complete(Slot& s, uint64_t nowPs)
{
    RayResult r;
    r.hit = s.kernel->hit();
    r.startPs = s.rayStartPs;
    r.endPs = nowPs;
    r.reads = s.reads;
    r.traversalReads = s.traversalReads;
    r.bytes = s.bytes;
    ++m_stats.rays;
    m_stats.lastFinishPs = std::max(m_stats.lastFinishPs, nowPs);
    if (m_sink) m_sink->rayDone(m_coreId, uint32_t(&s - m_slots.data()), s.ray, s.rayStartPs, nowPs, r.hit.valid());
    m_rays.finished(s.ray, r, nowPs); // may spawn children and wake idle slots
}

void CoreEngine::finishRay(Slot& s, uint64_t nowPs)
{
    complete(s, nowPs);
    startRay(s, nowPs);
}

void CoreEngine::wake(uint64_t timePs)
{
    for (auto& s : m_slots)
        if (!s.busy) startRay(s, timePs);
}

bool CoreEngine::peek(Issue& out) const
{
    // The slot that may issue first (the lowest index among equals), from the
    // compact issue times (kNever: no ray, or a request in flight).
    uint64_t best = kNever;
    uint32_t slot = 0;
    for (uint32_t i = 0; i < m_issueAt.size(); ++i)
        if (m_issueAt[i] < best) best = m_issueAt[i], slot = i;
    if (best == kNever) return false;
    out.slot = slot;
    out.timePs = best;
    out.req = m_slots[slot].kernel->request();
    out.table = isTableRegion(out.req.region);
    return true;
}

void CoreEngine::issued(uint32_t slot)
{
    Slot& s = m_slots[slot];
    GRUG_CHECK(s.busy && !s.waiting, "issue from an idle slot");
    s.waiting = true;
    s.issuePs = s.readyPs;
    mark(s);
}

void CoreEngine::respond(uint32_t slot, uint64_t timePs, const uint8_t* data)
{
    supplied(m_slots[slot], timePs, data);
    mark(m_slots[slot]);
}

void CoreEngine::supplied(Slot& s, uint64_t timePs, const uint8_t* data)
{
    const uint32_t slot = uint32_t(&s - m_slots.data());
    GRUG_CHECK(s.waiting, "response for a slot with nothing in flight");
    s.waiting = false;
    const MemRequest req = s.kernel->request();
    ++m_stats.requests;
    m_stats.memWaitPs += timePs - s.issuePs;
    ++m_stats.reads[int(req.region)];
    m_stats.bytes[int(req.region)] += req.bytes;
    ++s.reads;
    s.bytes += req.bytes;
    if (isTraversalRegion(req.region)) ++s.traversalReads;
    if (m_sink) m_sink->memory(m_coreId, slot, s.ray, req, s.issuePs, timePs);

    s.kernel->supply(data);
    const OpCounts& now = s.kernel->ops();
    OpCounts d;
    d.nodeVisits = now.nodeVisits - s.before.nodeVisits;
    d.leafVisits = now.leafVisits - s.before.leafVisits;
    d.triTests = now.triTests - s.before.triTests;
    d.pushes = now.pushes - s.before.pushes;
    d.pops = now.pops - s.before.pops;
    d.hashLookups = now.hashLookups - s.before.hashLookups;
    d.groupsVisited = now.groupsVisited - s.before.groupsVisited;
    d.ddaSteps = now.ddaSteps - s.before.ddaSteps;
    s.before = now;
    m_stats.ops += d;

    const uint64_t period = m_t.corePeriodPs;
    if (m_t.grug && d.groupsVisited > 0) {
        // The record arrived: the DDA starts on the unit's DDA, the walk on the core.
        // Cell mode: the cells stepped to the group's exit; group mode: one closed-form
        // exit per group crossed (d.groupsVisited is 1 here: one record per response).
        const uint64_t steps = m_t.ddaGroup ? d.groupsVisited * uint64_t(m_t.ddaGroupCycles)
                                            : (d.ddaSteps + m_t.ddaStepsPerCycle - 1) / m_t.ddaStepsPerCycle;
        const uint64_t busy = (m_t.ddaInitCycles + steps) * period;
        s.ddaStartPs = m_ddaCal.reserve(timePs, busy);
        s.ddaEndPs = s.ddaStartPs + busy;
        m_stats.ddaBusyPs += s.ddaEndPs - s.ddaStartPs;
        if (m_sink) m_sink->dda(m_coreId, s.ray, s.ddaStartPs, s.ddaEndPs);
        s.walkStartPs = timePs;
        s.inGroup = true;
        ++m_stats.groups;
    }
    const uint64_t cycles = d.nodeVisits * m_t.cyclesNode + d.leafVisits * m_t.cyclesLeaf +
                            d.triTests * m_t.cyclesTriangle + d.pushes * m_t.cyclesPush + d.pops * m_t.cyclesPop;
    const uint64_t end = alu(timePs, cycles);

    const bool done = s.kernel->done();
    // A second table read right after a table read (a non-uniform brick's block): the
    // unit forms its address from the first entry and issues it, one more lookup issue.
    if (m_t.grug && !done && isTableRegion(req.region) && isTableRegion(s.kernel->request().region)) {
        s.readyPs = end + uint64_t(m_t.hashCycles) * period;
        return;
    }
    if (m_t.grug && s.inGroup && (d.hashLookups > 0 || done)) {
        // The done buffer has both results once the walk and the DDA are finished.
        const uint64_t lo = std::max(s.ddaStartPs, s.walkStartPs), hi = std::min(s.ddaEndPs, end);
        if (hi > lo) m_stats.ddaHiddenPs += hi - lo;
        if (s.ddaEndPs > end) m_stats.ddaExposedPs += s.ddaEndPs - std::max(end, s.ddaStartPs);
        const uint64_t decision = std::max(end, s.ddaEndPs) + m_t.doneCycles * period;
        s.inGroup = false;
        if (done) return finishRay(s, decision);
        s.readyPs = decision + m_t.rehashCycles * period;
        return;
    }
    if (done) return finishRay(s, end);
    s.readyPs = end;
}

} // namespace grug
