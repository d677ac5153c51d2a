#include "Cache.h"

#include <algorithm>
#include <cstring>

#include "Sequencer.h"

namespace grug {

using namespace sc_core;

Cache::Cache(const sc_module_name& name, const CacheGeometry& g, const MemoryImage& img, bool ltContention,
             uint64_t periodPs)
    : sc_module(name), tSocket("tSocket"), iSocket("iSocket"), m_model(g), m_img(img), m_ltContention(ltContention),
      m_periodPs(periodPs), m_respPeq(this, &Cache::respondCb)
{
    tSocket.register_nb_transport_fw(this, &Cache::nbFw);
    tSocket.register_b_transport(this, &Cache::bTransport);
    iSocket.register_nb_transport_bw(this, &Cache::nbBw);
    m_decision = Sequencer::get().add(Sequencer::kMemory, [this] { decide(); });
}

void Cache::serve(tlm::tlm_generic_payload& p) const
{
    std::memcpy(p.get_data_ptr(), m_img.atAddress(p.get_address(), p.get_data_length()), p.get_data_length());
    p.set_response_status(tlm::TLM_OK_RESPONSE);
}

tlm::tlm_generic_payload* Cache::fillPayload(uint64_t lineAddr, Region r, uint32_t& bytes)
{
    // The line, clipped to the region that holds it (regions are 4 KiB aligned, so a
    // line never starts before its region; the last line of a region may end early).
    const uint64_t base = m_img.base(r), end = base + m_img.size(r);
    const uint64_t start = std::max(lineAddr, base);
    const uint64_t stop = std::min(lineAddr + m_model.geometry().lineBytes, end);
    bytes = uint32_t(stop - start);
    tlm::tlm_generic_payload* f = m_pool.get(start, bytes);
    TxnInfo& t = info(*f);
    t.region = r;
    t.slot = 0;
    t.unit = 0;
    t.issuePs = nowPs();
    return f;
}

tlm::tlm_sync_enum Cache::nbFw(tlm::tlm_generic_payload& p, tlm::tlm_phase& ph, sc_time& d)
{
    if (ph != tlm::BEGIN_REQ) return tlm::TLM_COMPLETED;
    const uint64_t arrive = nowPs() + uint64_t(d.value());
    info(p).arrivePs = arrive;
    m_inbox.push_back({arrive, &p});
    Sequencer::get().at(m_decision, arrive);
    ph = tlm::END_REQ;
    return tlm::TLM_UPDATED;
}

tlm::tlm_sync_enum Cache::nbBw(tlm::tlm_generic_payload& p, tlm::tlm_phase& ph, sc_time&)
{
    if (ph != tlm::BEGIN_RESP) return tlm::TLM_ACCEPTED;
    m_fills.push_back(&p);
    Sequencer::get().now(m_decision);
    return tlm::TLM_COMPLETED;
}

void Cache::lineReady(uint64_t token, uint64_t readyPs, uint64_t now)
{
    Pending& q = m_pending[size_t(token)];
    q.readyPs = std::max(q.readyPs, readyPs);
    if (--q.lines != 0) return;
    serve(*q.p);
    m_respPeq.notify(*q.p, tlm::BEGIN_RESP, ps(q.readyPs - now));
    q.live = false;
    q.p = nullptr;
    m_freeTokens.push_back(token);
}

void Cache::lineAccess(uint64_t token, uint64_t lineAddr, bool retried, uint64_t now)
{
    const Region r = info(*m_pending[size_t(token)].p).region;
    switch (m_model.access(lineAddr, r, token, retried)) {
    case CacheOutcome::Hit:
        lineReady(token, now + m_model.geometry().hitPs, now);
        break;
    case CacheOutcome::Merge:
        break; // answered with the line's fill
    case CacheOutcome::Stall:
        m_stalled.push_back({token, lineAddr});
        break;
    case CacheOutcome::Miss: {
        uint32_t bytes = 0;
        tlm::tlm_generic_payload* f = fillPayload(lineAddr, r, bytes);
        tlm::tlm_phase ph = tlm::BEGIN_REQ;
        // The tag check comes first; a stalled miss had it when it arrived.
        sc_time d = retried ? SC_ZERO_TIME : ps(m_model.geometry().hitPs);
        iSocket->nb_transport_fw(*f, ph, d);
        break;
    }
    }
}

void Cache::decide()
{
    const uint64_t now = nowPs();
    // Fills first: they free MSHRs and answer their waiters.
    std::vector<tlm::tlm_generic_payload*> fills;
    fills.swap(m_fills);
    for (tlm::tlm_generic_payload* f : fills) {
        for (uint64_t token : m_model.fill(f->get_address())) lineReady(token, now, now);
        m_pool.put(f);
    }
    // Misses waiting for an MSHR, oldest first.
    while (!m_stalled.empty() && !m_model.mshrFull()) {
        const Stalled s = m_stalled.front();
        m_stalled.pop_front();
        lineAccess(s.token, s.addr, true, now);
    }
    // Requests that have arrived, in arrival order.
    uint64_t later = UINT64_MAX;
    size_t keep = 0;
    for (size_t i = 0; i < m_inbox.size(); ++i) {
        const auto [arrive, p] = m_inbox[i];
        if (arrive > now) {
            later = std::min(later, arrive);
            m_inbox[keep++] = m_inbox[i];
            continue;
        }
        uint64_t token;
        if (m_freeTokens.empty()) {
            token = m_pending.size();
            m_pending.emplace_back();
        } else {
            token = m_freeTokens.back();
            m_freeTokens.pop_back();
        }
        const uint64_t first = m_model.lineOf(p->get_address());
        const uint64_t last = m_model.lineOf(p->get_address() + std::max(1u, p->get_data_length()) - 1);
        Pending& q = m_pending[size_t(token)];
        q.p = p;
        q.lines = uint32_t(last - first + 1);
        q.readyPs = now;
        q.live = true;
        for (uint64_t l = first; l <= last; ++l) lineAccess(token, m_model.lineAddress(l), false, now);
    }
    m_inbox.resize(keep);
    if (later != UINT64_MAX) Sequencer::get().at(m_decision, later);
}

void Cache::respondCb(tlm::tlm_generic_payload& p, const tlm::tlm_phase&)
{
    tlm::tlm_phase ph = tlm::BEGIN_RESP;
    sc_time d = SC_ZERO_TIME;
    tSocket->nb_transport_bw(p, ph, d);
}

void Cache::bTransport(tlm::tlm_generic_payload& p, sc_time& d)
{
    const uint64_t now = nowPs();
    const uint64_t t = now + uint64_t(d.value());
    info(p).arrivePs = t;
    m_model.ltPrune(now); // no core's local time is behind the kernel's
    const Region r = info(p).region;
    const uint64_t first = m_model.lineOf(p.get_address());
    const uint64_t last = m_model.lineOf(p.get_address() + std::max(1u, p.get_data_length()) - 1);
    uint64_t ready = t;
    for (uint64_t l = first; l <= last; ++l) {
        const uint64_t lineAddr = m_model.lineAddress(l);
        const CacheModel::LtResult res = m_model.ltAccess(lineAddr, r, t, m_ltContention);
        if (res.outcome != CacheOutcome::Miss) {
            ready = std::max(ready, res.readyPs);
            continue;
        }
        uint32_t bytes = 0;
        tlm::tlm_generic_payload* f = fillPayload(lineAddr, r, bytes);
        info(*f).issuePs = res.startPs;
        sc_time fd = ps(res.startPs - now);
        iSocket->b_transport(*f, fd);
        const uint64_t filled = now + uint64_t(fd.value());
        m_model.ltFill(lineAddr, res.startPs, filled);
        ready = std::max(ready, filled);
        m_pool.put(f);
    }
    serve(p);
    d = ps(ready - now);
}

CacheReport Cache::reportOf(const CacheStats& s, const CacheGeometry& g, uint64_t periodPs)
{
    const auto counts = [](const CacheCounts& c, CacheCountsReport& r) {
        r.accesses = c.accesses;
        r.hits = c.hits;
        r.misses = c.misses;
        r.merges = c.merges;
        r.mshrStalls = c.mshrStalls;
        r.hitRate = c.accesses ? double(c.hits) / double(c.accesses) : 0.0;
    };
    CacheReport r;
    counts(s.total, r);
    r.fills = s.fills;
    r.evictions = s.evictions;
    r.sets = g.sets;
    r.ways = g.ways;
    r.lineBytes = g.lineBytes;
    r.mshrs = g.mshrs;
    r.hitCycles = periodPs ? g.hitPs / periodPs : 0;
    for (int i = 0; i < kRegionCount; ++i) {
        const CacheCounts& c = s.byRegion[size_t(i)];
        if (c.accesses || c.mshrStalls) counts(c, r.byRegion[regionName(Region(i))]);
    }
    return r;
}

CacheReport Cache::report() const
{
    return reportOf(m_model.stats(), m_model.geometry(), m_periodPs);
}

} // namespace grug
