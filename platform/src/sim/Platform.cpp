#include "Platform.h"

#include <algorithm>

#include "Intersect.h"

namespace grug {

using namespace sc_core;

SchemeMachine::SchemeMachine(const sc_module_name& name, Scheme scheme, const TimedSpec& spec, const MemoryImage& img,
                             std::vector<RayJob> jobs, const SecondaryRays* secondary)
    : sc_module(name), m_scheme(scheme), m_spec(spec), m_source(std::move(jobs), secondary)
{
    const bool grug = scheme == Scheme::Grug;
    const bool tableInDram = grug && spec.table.inDram;
    const uint32_t requesters = spec.cores + (tableInDram ? 1 : 0);
    InterconnectConfig noc = spec.noc;
    noc.ltContention = spec.ltContention;
    m_noc = std::make_unique<Interconnect>("interconnect", noc, requesters);
    m_dram = std::make_unique<Dram>("dram", spec.dram, spec.ltContention, img, spec.windowPs);
    const uint64_t period = spec.timing.corePeriodPs;
    if (spec.l2.enabled) {
        m_l2 = std::make_unique<Cache>("l2", spec.l2.geometry, img, spec.ltContention, period);
        m_noc->iSocket.bind(m_l2->tSocket);
        m_l2->iSocket.bind(m_dram->tSocket);
    } else {
        m_noc->iSocket.bind(m_dram->tSocket);
    }
    if (grug) m_table = std::make_unique<TableMemory>("table", spec.table, img, spec.cores);
    if (tableInDram && spec.tableCache.enabled) {
        m_tableCache = std::make_unique<Cache>("table_cache", spec.tableCache.geometry, img, spec.ltContention, period);
        m_table->iSocket->bind(m_tableCache->tSocket);
        m_tableCache->iSocket.bind(m_noc->tSocket);
    } else if (tableInDram) {
        m_table->iSocket->bind(m_noc->tSocket);
    }

    CoreTiming timing = spec.timing;
    timing.grug = grug;
    auto factory = [&img, scheme]() { return makeKernel(scheme, img); };
    for (uint32_t i = 0; i < spec.cores; ++i) {
        const std::string n = "core" + std::to_string(i);
        m_cores.push_back(std::make_unique<Core>(n.c_str(), spec.mode, spec.quantumPs, timing, factory, m_source));
        if (spec.l1.enabled) {
            const std::string ln = "l1_" + std::to_string(i);
            m_l1.push_back(std::make_unique<Cache>(ln.c_str(), spec.l1.geometry, img, spec.ltContention, period));
            m_cores.back()->iSocket.bind(m_l1.back()->tSocket);
            m_l1.back()->iSocket.bind(m_noc->tSocket);
        } else {
            m_cores.back()->iSocket.bind(m_noc->tSocket);
        }
        if (grug) m_cores.back()->unit()->tableSocket.bind(m_table->tSocket);
    }
}

void SchemeMachine::observe(EngineSink* sink)
{
    for (uint32_t i = 0; i < m_cores.size(); ++i) m_cores[i]->engine().setSink(sink, i);
}

void SchemeMachine::traceVcd(sc_trace_file* tf) const
{
    const std::string n = name();
    for (const auto& c : m_cores) {
        sc_trace(tf, c->slotsWaiting, std::string(c->name()) + ".slots_waiting");
        if (c->unit()) sc_trace(tf, c->unit()->lookupsInFlight, std::string(c->unit()->name()) + ".lookups_in_flight");
    }
    sc_trace(tf, m_noc->reqQueueDepth, n + ".interconnect.req_queue");
    sc_trace(tf, m_dram->queueDepth, n + ".dram.queue");
}

uint64_t SchemeMachine::endPs() const
{
    uint64_t end = 0;
    for (const auto& c : m_cores) end = std::max(end, c->engine().stats().lastFinishPs);
    return end;
}

SchemeStats SchemeMachine::functionalStats() const
{
    SchemeStats st;
    st.scheme = m_scheme;
    st.rays = results().size();
    st.traversalReadsPerRay.resize(results().size());
    st.readsPerRay.resize(results().size());
    for (const auto& c : m_cores) {
        const EngineStats& e = c->engine().stats();
        for (int r = 0; r < kRegionCount; ++r) {
            st.reads[size_t(r)] += e.reads[size_t(r)];
            st.bytes[size_t(r)] += e.bytes[size_t(r)];
        }
        st.ops += e.ops;
    }
    const auto& jobs = m_source.jobs();
    for (size_t i = 0; i < results().size(); ++i) {
        const RayResult& r = results()[i];
        if (r.hit.valid()) ++st.hits;
        if (rayIsValid(jobs[i].ray)) ++st.validRays;
        st.readsPerRay[i] = r.reads;
        st.traversalReadsPerRay[i] = r.traversalReads;
        st.readsHist.add(r.reads);
        st.traversalReadsHist.add(r.traversalReads);
        TypeStats& ts = st.byType[int(jobs[i].type)];
        ++ts.rays;
        ts.hits += r.hit.valid();
        ts.reads += r.reads;
        ts.traversalReads += r.traversalReads;
        ts.bytes += r.bytes;
        ts.cycles += (r.endPs - r.startPs) / m_spec.timing.corePeriodPs;
    }
    return st;
}

TimedReport SchemeMachine::report() const
{
    const uint64_t end = endPs();
    const double clockHz = 1e12 / double(m_spec.timing.corePeriodPs);
    const double seconds = double(end) * 1e-12;
    TimedReport r;
    uint64_t dda = 0, hidden = 0, exposed = 0, alu = 0, memWait = 0, reqs = 0, groups = 0;
    for (const auto& c : m_cores) {
        const EngineStats& e = c->engine().stats();
        r.cores.push_back({e.rays, end ? double(e.aluBusyPs) / double(end) : 0.0, e.requests,
                           e.requests ? double(e.memWaitPs) / double(e.requests) * 1e-3 : 0.0});
        dda += e.ddaBusyPs;
        hidden += e.ddaHiddenPs;
        exposed += e.ddaExposedPs;
        alu += e.aluBusyPs;
        memWait += e.memWaitPs;
        reqs += e.requests;
        groups += e.groups;
    }
    double cycleSum = 0;
    for (const RayResult& res : results()) cycleSum += double((res.endPs - res.startPs) / m_spec.timing.corePeriodPs);
    r.simulatedNs = double(end) * 1e-3;
    r.totalCycles = end / m_spec.timing.corePeriodPs;
    r.raysPerSecondModelled = seconds > 0 ? double(results().size()) / seconds : 0.0;
    r.cyclesPerRayMean = results().empty() ? 0.0 : cycleSum / double(results().size());
    r.coreClockMhz = clockHz * 1e-6;
    r.meanMemoryLatencyNs = reqs ? double(memWait) / double(reqs) * 1e-3 : 0.0;
    r.aluBusyFraction = end ? double(alu) / double(end) / double(m_cores.size()) : 0.0;
    if (m_scheme == Scheme::Grug) {
        r.overlap = OverlapReport{double(dda) * 1e-3,
                                  double(hidden) * 1e-3,
                                  double(exposed) * 1e-3,
                                  dda ? double(hidden) / double(dda) : 0.0,
                                  dda ? double(exposed) / double(dda) : 0.0,
                                  groups};
        r.tableMemory = m_table->report();
    }
    r.interconnect = m_noc->report(end);
    r.dram = m_dram->report(end);
    if (!m_l1.empty() || m_l2 || m_tableCache) r.caches = cachesReport();
    return r;
}

CachesReport SchemeMachine::cachesReport() const
{
    CachesReport r;
    if (!m_l1.empty()) {
        CacheStats sum;
        std::vector<CacheCoreReport> perCore;
        for (const auto& c : m_l1) {
            const CacheCounts& t = c->model().stats().total;
            sum += c->model().stats();
            perCore.push_back({t.accesses, t.hits, t.misses, t.merges, t.mshrStalls});
        }
        r.l1 = Cache::reportOf(sum, m_l1.front()->model().geometry(), m_spec.timing.corePeriodPs);
        r.l1->perCore = perCore;
    }
    if (m_l2) r.l2 = m_l2->report();
    if (m_tableCache) r.tableCache = m_tableCache->report();
    return r;
}

} // namespace grug
