// Calendar bookings of the loosely-timed banked DRAM; see DramCalendar.h.
#include "DramCalendar.h"

#include <algorithm>

#include "Clock.h"
#include "geometry/Error.h"

namespace grug {

DramCalendar::DramCalendar(const DramConfig& cfg)
    : m_cfg(cfg.validated()), m_t(cfg.timing()), m_openPage(cfg.pagePolicy == DramPagePolicy::Open),
      m_groupRd(m_t.tRdToRdBg > m_t.tRdToRd), m_actRules(m_t.tRrdS || m_t.tRrdL || m_t.tFaw),
      m_groupAct(m_t.tRrdL > m_t.tRrdS)
{
    m_channels.resize(m_cfg.channels);
    for (Channel& ch : m_channels) {
        ch.banks.resize(m_cfg.banks);
        ch.counts.resize(m_cfg.banks);
        ch.nextRefresh = m_cfg.refresh ? m_t.tRefi : kNeverPs;
        // Each calendar's bookings all last the same time, its minimum.
        ch.bus = Calendar(m_t.tRdToRd);
        ch.act = Calendar(m_t.tRrdS);
        if (m_groupRd) ch.groupRd.assign(m_cfg.bankGroups, Calendar(m_t.tRdToRdBg));
        if (m_groupAct) ch.groupAct.assign(m_cfg.bankGroups, Calendar(m_t.tRrdL));
    }
}

uint64_t DramCalendar::readSlot(const Channel& ch, uint32_t group, uint64_t t) const
{
    for (;;) {
        t = ch.bus.earliest(t, m_t.tRdToRd);
        if (!m_groupRd) return t;
        const uint64_t g = ch.groupRd[group].earliest(t, m_t.tRdToRdBg);
        if (g == t) return t;
        t = g;
    }
}

uint64_t DramCalendar::fawConflict(const Channel& ch, uint64_t t) const
{
    const std::vector<uint64_t>& a = ch.acts;
    const size_t p = size_t(std::lower_bound(a.begin(), a.end(), t) - a.begin());
    // Windows of five consecutive ACTs that contain t: four others around position p.
    for (int b = int(std::min<size_t>(4, p)); b >= 0; --b) {
        const size_t before = size_t(b), after = 4 - before;
        if (p + after > a.size()) continue;
        const uint64_t first = before ? a[p - before] : t;
        const uint64_t last = after ? a[p + after - 1] : t;
        if (last - first < m_t.tFaw) return (before ? a[p - before] : a[p]) + m_t.tFaw;
    }
    return 0;
}

uint64_t DramCalendar::actSlot(const Channel& ch, uint32_t group, uint64_t t) const
{
    if (!m_actRules) return t;
    for (;;) {
        uint64_t next = t;
        if (m_t.tRrdS) next = ch.act.earliest(next, m_t.tRrdS);
        if (m_groupAct) next = ch.groupAct[group].earliest(next, m_t.tRrdL);
        if (next == t && m_t.tFaw) {
            const uint64_t moved = fawConflict(ch, t);
            if (moved) next = std::max(moved, t + m_t.tCk); // always progress
        }
        if (next == t) return t;
        t = clockEdgeAtOrAfter(next, m_t.tCk); // commands stay on the clock grid
    }
}

void DramCalendar::bookRead(Channel& ch, uint32_t group, uint64_t rd)
{
    ch.bus.book(rd, m_t.tRdToRd);
    if (m_groupRd) ch.groupRd[group].book(rd, m_t.tRdToRdBg);
}

void DramCalendar::bookAct(Channel& ch, uint32_t group, uint64_t act)
{
    if (!m_actRules) return;
    if (m_t.tRrdS) ch.act.book(act, m_t.tRrdS);
    if (m_groupAct) ch.groupAct[group].book(act, m_t.tRrdL);
    if (m_t.tFaw) ch.acts.insert(std::upper_bound(ch.acts.begin(), ch.acts.end(), act), act);
}

uint64_t DramCalendar::activeResidencyPs(uint32_t channel, uint64_t endPs) const
{
    const Channel& ch = m_channels.at(channel);
    IntervalUnion u = ch.active;
    for (const auto& b : ch.banks)
        for (const Epoch& e : b) u.add(e.act, std::max(e.act, closeOf(e, endPs)));
    return u.length(endPs);
}

size_t DramCalendar::epochs() const
{
    size_t n = 0;
    for (const Channel& ch : m_channels)
        for (const auto& b : ch.banks) n += b.size();
    return n;
}

void DramCalendar::prune(uint64_t t)
{
    // Cheap to skip: pruning only bounds memory and search lengths, and every bank
    // is looked at, so do it once per 512 clocks of the kernel's time (every 64 clocks
    // moved each bank's kept epochs eight times as often: 2.4 % more instructions).
    if (t < m_nextPrune) return;
    m_nextPrune = t + 512 * m_t.tCk;
    // An epoch can go once its successor has activated by t: every gap before that
    // successor lies in the past. Each bank keeps at least its last epoch (its row
    // state for whatever comes next).
    for (Channel& ch : m_channels) {
        uint64_t settled = t; // no epoch added later activates before a kept one
        for (auto& b : ch.banks) {
            size_t drop = 0;
            while (drop + 1 < b.size() && b[drop + 1].act <= t) ++drop;
            for (size_t k = 0; k < drop; ++k) ch.active.add(b[k].act, closeOf(b[k], kNeverPs));
            if (drop) b.erase(b.begin(), b.begin() + long(drop));
            if (!b.empty()) settled = std::min(settled, b.front().act);
        }
        ch.active.settle(settled);
        ch.bus.prune(t);
        for (Calendar& c : ch.groupRd) c.prune(t);
        ch.act.prune(t);
        for (Calendar& c : ch.groupAct) c.prune(t);
        // An ACT older than t - tFAW shares no window with one booked at t or later.
        const uint64_t keep = t > m_t.tFaw ? t - m_t.tFaw : 0;
        size_t old = 0;
        while (old < ch.acts.size() && ch.acts[old] < keep) ++old;
        if (old) ch.acts.erase(ch.acts.begin(), ch.acts.begin() + long(old));
    }
}

// Refreshes due up to `upTo`, appended after everything booked in the channel: the
// REF waits until every bank may precharge (open rows close tRP before it), then
// blocks the banks for tRFC.
void DramCalendar::ensureRefresh(Channel& ch, uint64_t upTo, DramStats& st)
{
    while (ch.nextRefresh <= upTo) {
        const uint64_t nominal = ch.nextRefresh;
        uint64_t ref = nominal;
        for (const auto& b : ch.banks) {
            if (b.empty()) continue;
            const Epoch& e = b.back();
            ref = std::max(ref, (e.pre == kOpen ? e.minPre : e.pre) + m_t.tRp);
        }
        for (auto& b : ch.banks) {
            if (!b.empty() && b.back().pre == kOpen) {
                Epoch& e = b.back();
                e.pre = std::max(e.minPre, nominal >= m_t.tRp ? nominal - m_t.tRp : 0);
                e.pre = std::min(e.pre, ref - m_t.tRp);
                e.pre = std::max(e.pre, e.minPre);
            }
            Epoch r;
            r.refresh = true;
            r.arrival = nominal;
            r.act = ref;
            r.minPre = r.pre = ref + m_t.tRfc - m_t.tRp; // the next ACT no earlier than ref + tRFC
            b.push_back(r);
        }
        ++st.refreshes;
        ch.nextRefresh += m_t.tRefi;
    }
}

uint64_t DramCalendar::book(const DramAddress& a, uint64_t request, bool autoPre, uint64_t t, DramStats& st)
{
    GRUG_CHECK(t % m_t.tCk == 0, "DRAM booking off the clock grid at " << t);
    Channel& ch = m_channels.at(a.channel);
    std::vector<Epoch>& ep = ch.banks.at(a.bank);
    const uint32_t group = m_cfg.bankGroupOf(a.bank);
    {
        uint64_t last = t;
        if (!ep.empty()) last = std::max(last, ep.back().pre == kOpen ? ep.back().minPre : ep.back().pre);
        ensureRefresh(ch, last + m_t.tRefi, st);
    }
    const size_t n = ep.size();

    struct Option {
        bool valid = false, hit = false, miss = false, conflict = false;
        long k = -1; // hit: the epoch; new epoch: inserted after epoch k (-1: before all)
        uint64_t preK = 0, act = 0, rd = 0, minPre = 0;
    } best;
    auto consider = [&](const Option& o) {
        if (o.valid) best = o;
    };

    // Epochs closed before t can offer neither a hit nor a gap after t. PRE times
    // grow with the epoch index (the last epoch may be open: kOpen is the largest).
    const size_t first =
        size_t(std::partition_point(ep.begin(), ep.end(), [&](const Epoch& e) { return e.pre < t; }) - ep.begin());
    // (a) Row hits. Later epochs activate later, so the first one that serves is the
    // best hit.
    for (size_t k = first; k < n && !best.valid; ++k) {
        const Epoch& e = ep[k];
        if (e.refresh || e.row != a.row) continue;
        if (!m_openPage && e.owner != request) continue;
        if (e.pre != kOpen && t > e.pre) continue; // closed before the burst arrived
        Option o;
        o.hit = true;
        o.k = long(k);
        o.rd = readSlot(ch, group, std::max(t, e.act + m_t.tRcd));
        o.minPre = std::max(e.minPre, o.rd + m_t.tRdToPre);
        // FR-FCFS serves this hit before the next row's PRE. That row was booked
        // first and its times are already answered, so they stay: when the hit's RD
        // ends after the booked PRE the bank is over-committed by a few bursts (an
        // approximation that keeps the row-hit rate of the reference scheduler;
        // without it LT is 5-12 % slow in DRAM latency).
        o.valid = true;
        consider(o);
    }
    // (b) A new epoch after epoch k (k = -1: before the first, on a bank never used
    // before it). ACT times grow with k, so the first gap that fits is the best.
    const Option hit = best;
    best = Option{};
    // Every new epoch activates at or after t, so its RD is no earlier than t + tRCD:
    // a hit that reads by then is chosen whatever (b) finds (ties go to the hit).
    const bool hitWins = hit.valid && hit.rd <= t + m_t.tRcd;
    // The shortest epoch: ACT, then PRE no earlier than tRAS or the RD's tRCD + tRdToPre, then tRP.
    const uint64_t shortest = std::max(m_t.tRas, m_t.tRcd + m_t.tRdToPre) + m_t.tRp;
    for (long k = long(first) - 1; k < long(n) && !best.valid && !hitWins; ++k) {
        uint64_t preK = 0, act = t;
        bool miss = false;
        if (k >= long(first) && size_t(k + 1) < n) {
            // From here on PRE >= t, so the ACT below is at least this epoch's minPre
            // (a refresh: its end) + tRP, whatever t: a gap too short for that is
            // skipped before the exact rule.
            const Epoch& e = ep[size_t(k)];
            if ((e.refresh ? e.pre : e.minPre) + m_t.tRp + shortest > ep[size_t(k + 1)].act) continue;
        }
        if (k >= 0) {
            const Epoch& e = ep[size_t(k)];
            if (e.refresh) {
                preK = e.pre;
            } else if (e.pre == kOpen) {
                preK = std::max(e.minPre, t);
                miss = true;
            } else {
                // The row closes when this burst needs the bank, if that is earlier.
                preK = std::max(e.minPre, std::min(e.pre, t));
                miss = e.pre > t;
            }
            act = std::max(t, preK + m_t.tRp);
        }
        // The slots below only move ACT and RD later, so a gap too short for the
        // unmoved ACT cannot fit: skip it without searching the calendars.
        if (size_t(k + 1) < n && act + shortest > ep[size_t(k + 1)].act) continue;
        Option o;
        o.k = k;
        o.preK = preK;
        o.miss = miss;
        o.act = actSlot(ch, group, act);
        o.conflict = o.act > t + (o.miss ? m_t.tRp : 0);
        o.rd = readSlot(ch, group, o.act + m_t.tRcd);
        o.minPre = std::max(o.act + m_t.tRas, o.rd + m_t.tRdToPre);
        o.valid = size_t(k + 1) == n || o.minPre + m_t.tRp <= ep[size_t(k + 1)].act;
        consider(o);
    }
    GRUG_CHECK(best.valid || hitWins, "no DRAM booking found (appending after the last epoch always fits)");
    if (hit.valid && (hitWins || hit.rd <= best.rd)) best = hit;

    bookRead(ch, group, best.rd);
    DramBankCounts& bc = ch.counts[a.bank];
    ++bc.bursts;
    ++st.bursts;
    st.bytes += m_cfg.burstBytes;
    st.dataBusBusyPs += m_t.tBurst;
    if (best.hit) {
        ++st.rowHits;
        ++bc.rowHits;
        Epoch& e = ep[size_t(best.k)];
        e.minPre = best.minPre;
        if (e.pre != kOpen) {
            // Never past what the next epoch's booked ACT allows (see above).
            e.pre = std::max(e.pre, e.minPre);
            if (size_t(best.k) + 1 < ep.size()) e.pre = std::min(e.pre, ep[size_t(best.k) + 1].act - m_t.tRp);
        } else if (autoPre)
            e.pre = e.minPre;
    } else {
        if (best.miss)
            ++st.rowMisses, ++bc.rowMisses;
        else
            ++st.rowEmpties, ++bc.rowEmpties;
        if (best.conflict) ++st.bankConflicts;
        if (best.k >= 0 && !ep[size_t(best.k)].refresh) ep[size_t(best.k)].pre = best.preK;
        bookAct(ch, group, best.act);
        Epoch e;
        e.row = a.row;
        e.arrival = t;
        e.act = best.act;
        e.minPre = best.minPre;
        e.owner = request;
        const size_t at = size_t(best.k + 1);
        if (autoPre) {
            e.pre = e.minPre;
        } else if (at < n) {
            // Open page: the row stays open until the next epoch's request needs the bank.
            e.pre = std::clamp(ep[at].arrival, e.minPre, ep[at].act - m_t.tRp);
        }
        ep.insert(ep.begin() + long(at), e);
    }
    return best.rd + m_t.tCl + m_t.tBurst;
}

} // namespace grug
