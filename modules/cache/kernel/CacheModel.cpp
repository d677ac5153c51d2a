#include "CacheModel.h"

#include <algorithm>

#include "geometry/Error.h"

namespace grug {

CacheGeometry CacheGeometry::fromCapacity(uint64_t bytes, uint32_t lineBytes, uint32_t ways, uint32_t mshrs,
                                          uint64_t hitPs)
{
    CacheGeometry g;
    g.lineBytes = lineBytes;
    g.ways = std::max<uint32_t>(1, ways);
    g.sets = uint32_t(std::max<uint64_t>(1, bytes / (uint64_t(lineBytes) * g.ways)));
    g.mshrs = std::max<uint32_t>(1, mshrs);
    g.hitPs = hitPs;
    return g;
}

CacheModel::CacheModel(const CacheGeometry& g) : m_g(g)
{
    GRUG_CHECK(g.lineBytes > 0 && (g.lineBytes & (g.lineBytes - 1)) == 0, "cache line size must be a power of two");
    GRUG_CHECK(g.sets >= 1 && g.ways >= 1 && g.mshrs >= 1, "cache needs at least one set, way and MSHR");
    m_lineShift = 0;
    while ((uint32_t(1) << m_lineShift) < g.lineBytes) ++m_lineShift;
    m_ways.resize(size_t(g.sets) * g.ways);
}

CacheModel::Way* CacheModel::find(uint64_t line)
{
    Way* set = &m_ways[size_t(line % m_g.sets) * m_g.ways];
    for (uint32_t w = 0; w < m_g.ways; ++w)
        if (set[w].valid && set[w].line == line) return &set[w];
    return nullptr;
}

const CacheModel::Way* CacheModel::find(uint64_t line) const
{
    return const_cast<CacheModel*>(this)->find(line);
}

bool CacheModel::contains(uint64_t addr) const
{
    return find(lineOf(addr)) != nullptr;
}

CacheModel::Way& CacheModel::install(uint64_t line)
{
    Way* set = &m_ways[size_t(line % m_g.sets) * m_g.ways];
    Way* victim = &set[0];
    for (uint32_t w = 0; w < m_g.ways; ++w) {
        if (!set[w].valid) {
            victim = &set[w];
            break;
        }
        if (set[w].lastUse < victim->lastUse) victim = &set[w];
    }
    if (victim->valid) ++m_stats.evictions;
    ++m_stats.fills;
    victim->valid = true;
    victim->line = line;
    victim->lastUse = ++m_clock;
    return *victim;
}

void CacheModel::count(Region r, CacheOutcome o)
{
    for (CacheCounts* c : {&m_stats.total, &m_stats.byRegion[size_t(r)]}) {
        switch (o) {
        case CacheOutcome::Hit:
            ++c->hits;
            break;
        case CacheOutcome::Merge:
            ++c->merges;
            break;
        case CacheOutcome::Miss:
            ++c->misses;
            break;
        case CacheOutcome::Stall:
            ++c->mshrStalls;
            continue; // not yet an access
        }
        ++c->accesses;
    }
}

CacheOutcome CacheModel::access(uint64_t addr, Region r, uint64_t token, bool retried)
{
    const uint64_t line = lineOf(addr);
    CacheOutcome o;
    if (Way* w = find(line)) {
        w->lastUse = ++m_clock;
        o = CacheOutcome::Hit;
    } else if (auto it = m_mshr.find(line); it != m_mshr.end()) {
        it->second.push_back(token);
        o = CacheOutcome::Merge;
    } else if (mshrFull()) {
        if (!retried) count(r, CacheOutcome::Stall);
        return CacheOutcome::Stall;
    } else {
        m_mshr[line].push_back(token);
        o = CacheOutcome::Miss;
    }
    count(r, o);
    return o;
}

std::vector<uint64_t> CacheModel::fill(uint64_t addr)
{
    const uint64_t line = lineOf(addr);
    auto it = m_mshr.find(line);
    GRUG_CHECK(it != m_mshr.end(), "cache fill of a line without an MSHR");
    std::vector<uint64_t> waiters = std::move(it->second);
    m_mshr.erase(it);
    if (!find(line)) install(line);
    return waiters;
}

uint64_t CacheModel::ltMshrFree(uint64_t t) const
{
    // The earliest s >= t at which a fill of the mean duration so far, [s, s + d),
    // overlaps fewer than `mshrs` booked fills (the fill's own duration is known only
    // once it is back). The count only drops at an interval's end, so s is t or one
    // of the ends.
    const uint64_t d = m_ltFills ? std::max<uint64_t>(1, m_ltFillPs / m_ltFills) : 1;
    auto overlapping = [this, d](uint64_t s) {
        uint32_t n = 0;
        for (const auto& iv : m_ltMshr) n += iv.first < s + d && s < iv.second;
        return n;
    };
    if (overlapping(t) < m_g.mshrs) return t;
    std::vector<uint64_t> ends;
    for (const auto& iv : m_ltMshr)
        if (iv.second > t) ends.push_back(iv.second);
    std::sort(ends.begin(), ends.end());
    for (uint64_t e : ends)
        if (overlapping(e) < m_g.mshrs) return e;
    return ends.empty() ? t : ends.back(); // past the last end nothing overlaps
}

CacheModel::LtResult CacheModel::ltAccess(uint64_t addr, Region r, uint64_t t, bool limitMshrs)
{
    const uint64_t line = lineOf(addr);
    LtResult res;
    uint64_t readyPs = 0;
    bool found = false;
    if (Way* w = find(line)) {
        w->lastUse = ++m_clock;
        found = true;
    } else if (auto it = m_ltPending.find(line); it != m_ltPending.end()) {
        readyPs = it->second; // its fill is booked but not yet installed
        found = true;
    }
    if (found) {
        if (readyPs <= t + m_g.hitPs) {
            res.outcome = CacheOutcome::Hit;
            res.readyPs = t + m_g.hitPs;
        } else {
            res.outcome = CacheOutcome::Merge; // its fill is still on the way
            res.readyPs = readyPs;
        }
        count(r, res.outcome);
        return res;
    }
    res.outcome = CacheOutcome::Miss;
    const uint64_t want = t + m_g.hitPs;
    res.startPs = limitMshrs ? ltMshrFree(want) : want;
    if (res.startPs > want) count(r, CacheOutcome::Stall);
    count(r, CacheOutcome::Miss);
    return res;
}

void CacheModel::ltFill(uint64_t addr, uint64_t startPs, uint64_t readyPs)
{
    const uint64_t line = lineOf(addr);
    if (!find(line)) m_ltPending[line] = readyPs;
    if (readyPs > startPs) m_ltMshr.push_back({startPs, readyPs});
    m_ltFillPs += readyPs - startPs;
    ++m_ltFills;
}

void CacheModel::ltPrune(uint64_t nowPs)
{
    m_ltMshr.erase(std::remove_if(m_ltMshr.begin(), m_ltMshr.end(),
                                  [nowPs](const std::pair<uint64_t, uint64_t>& iv) { return iv.second <= nowPs; }),
                   m_ltMshr.end());
    // Fills that have arrived by now are installed in the order they arrived (as in AT,
    // a line takes a way only when its fill is there).
    std::vector<std::pair<uint64_t, uint64_t>> due; // (ready, line)
    for (const auto& [line, ready] : m_ltPending)
        if (ready <= nowPs) due.push_back({ready, line});
    if (due.empty()) return;
    std::sort(due.begin(), due.end());
    for (const auto& [ready, line] : due) {
        m_ltPending.erase(line);
        if (!find(line)) install(line);
    }
}

} // namespace grug
