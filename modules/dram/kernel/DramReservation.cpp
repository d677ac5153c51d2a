// Loosely-timed DRAM reservations; see DramReservation.h.
#include "DramReservation.h"

#include <algorithm>

#include "FixedDram.h"
#include "geometry/Error.h"

namespace grug {

DramReservation::DramReservation(const DramConfig& cfg, bool contention)
    : m_cfg(cfg.validated()), m_t(cfg.timing()), m_contention(contention), m_decoder(cfg), m_calendar(cfg),
      m_fresh(cfg, false)
{
    const uint32_t n = m_cfg.model == DramModelKind::Fixed ? 1 : m_cfg.channels;
    m_stats.resize(n);
    if (!m_contention) m_idle.assign(n, m_fresh);
    m_queued.assign(n, ControllerQueue(m_cfg.queueDepth));
    m_touched.assign(m_cfg.channels, 0);
    m_lastRd.assign(m_cfg.channels, 0);
}

void DramReservation::prune(uint64_t t)
{
    if (!m_contention || m_cfg.model != DramModelKind::Banked) return;
    m_calendar.prune(t);
    if (t < m_nextQueuePrune) return;
    m_nextQueuePrune = t + 64 * m_t.tCk;
    for (ControllerQueue& q : m_queued) q.prune(t);
}

std::vector<DramBankCounts> DramReservation::bankCounts(uint32_t channel) const
{
    if (!m_contention || m_cfg.model != DramModelKind::Banked) return {};
    return m_calendar.bankCounts(channel);
}

uint64_t DramReservation::activeResidencyPs(uint32_t channel, uint64_t endPs) const
{
    if (!m_contention || m_cfg.model != DramModelKind::Banked) return 0;
    return m_calendar.activeResidencyPs(channel, endPs);
}

DramStats DramReservation::stats() const
{
    DramStats s;
    for (const DramStats& c : m_stats) s += c;
    return s;
}

uint64_t DramReservation::reserveFixed(uint32_t bytes, uint64_t nowPs)
{
    // The same arithmetic as FixedDram, on a busy-until pipe.
    const uint64_t ser = fixedSerialisationPs(m_cfg.fixedBytesPerSecond, bytes);
    const uint64_t start = m_contention ? std::max(nowPs, m_pipeFreePs) : nowPs;
    if (m_contention) m_pipeFreePs = start + ser;
    const uint64_t finish = start + ser + m_cfg.fixedLatencyPs;
    DramStats& st = m_stats[0];
    ++st.reads;
    st.bytes += bytes;
    st.bursts += (bytes + m_cfg.burstBytes - 1) / m_cfg.burstBytes;
    st.dataBusBusyPs += ser;
    st.addLatency(finish - nowPs);
    return finish;
}

// Contention off: the request's own idle copy of the channel, in call order.
uint64_t DramReservation::reserveIdleBurst(TimingChecker& ck, DramStats& st, const DramAddress& a, bool autoPre,
                                           uint64_t t)
{
    const BankState& bank = ck.bank(a.bank);
    if (bank.hits(a.row)) {
        ++st.rowHits;
    } else {
        if (bank.isOpen()) {
            ++st.rowMisses;
            const uint64_t pre = ck.earliest(DramCommand::Pre, a.bank, t);
            if (pre > t) ++st.bankConflicts;
            ck.insert(DramCommand::Pre, a.bank, pre);
        } else {
            ++st.rowEmpties;
            if (bank.nextAct() > t) ++st.bankConflicts;
        }
        ck.insert(DramCommand::Act, a.bank, ck.earliest(DramCommand::Act, a.bank, t), a.row);
    }
    const uint64_t rd = ck.earliest(DramCommand::Rd, a.bank, t);
    ck.insert(DramCommand::Rd, a.bank, rd, a.row, autoPre);
    ++st.bursts;
    st.bytes += m_cfg.burstBytes;
    st.dataBusBusyPs += m_t.tBurst;
    return rd + m_t.tCl + m_t.tBurst;
}

uint64_t DramReservation::reserve(uint64_t addr, uint32_t bytes, uint64_t nowPs)
{
    GRUG_CHECK(bytes > 0, "empty DRAM reservation at " << addr);
    if (m_cfg.model == DramModelKind::Fixed) return reserveFixed(bytes, nowPs);

    const uint64_t t = m_fresh.alignUp(nowPs);
    const uint64_t request = m_requests++;
    const uint64_t base = m_decoder.burstBase(addr);
    const uint64_t n = m_decoder.burstCount(addr, bytes);
    std::vector<DramAddress>& bursts = m_bursts;
    bursts.clear();
    for (uint64_t i = 0; i < n; ++i) bursts.push_back(m_decoder.decode(base + i * m_decoder.burstBytes()));

    // The channels the request needs, each once (m_touched is all zero between calls).
    std::vector<uint32_t>& chans = m_chans;
    chans.clear();
    for (const DramAddress& a : bursts)
        if (!m_touched[a.channel]) m_touched[a.channel] = 1, chans.push_back(a.channel);
    for (uint32_t c : chans) {
        m_touched[c] = 0;
        m_lastRd[c] = 0;
        // Without contention each request books a private, idle copy of its channels.
        if (!m_contention) m_idle[c] = m_fresh;
    }
    // Back-pressure: the request enters once every channel it needs has room.
    uint64_t entry = t;
    if (m_contention) {
        for (uint32_t c : chans) entry = std::max(entry, m_queued[c].admission(t));
        entry = m_fresh.alignUp(entry);
    }
    uint64_t finish = 0;
    for (size_t i = 0; i < bursts.size(); ++i) {
        const DramAddress& a = bursts[i];
        // Closed page: one access per row of the request, as in DramChannel.
        bool autoPre = m_cfg.pagePolicy == DramPagePolicy::Closed;
        for (size_t j = i + 1; j < bursts.size() && autoPre; ++j)
            if (bursts[j].channel == a.channel && bursts[j].bank == a.bank && bursts[j].row == a.row) autoPre = false;
        const uint64_t done = m_contention ? m_calendar.book(a, request, autoPre, entry, m_stats[a.channel])
                                           : reserveIdleBurst(m_idle[a.channel], m_stats[a.channel], a, autoPre, t);
        finish = std::max(finish, done);
        m_lastRd[a.channel] = std::max(m_lastRd[a.channel], done - m_t.tCl - m_t.tBurst);
    }
    for (uint32_t c : chans) {
        if (m_contention) m_queued[c].add(entry, m_lastRd[c]);
        ++m_stats[c].reads;
        m_stats[c].addLatency(finish - nowPs);
    }
    return finish;
}

} // namespace grug
