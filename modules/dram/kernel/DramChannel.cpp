// The banked channel: scheduler, command issue and completions; see DramChannel.h.
#include "DramChannel.h"

#include <algorithm>
#include <utility>

#include "geometry/Error.h"

namespace grug {

namespace {
constexpr size_t kNone = ~size_t(0);
} // namespace

DramChannel::DramChannel(const DramConfig& cfg, uint32_t index)
    : m_cfg(cfg.validated()), m_t(cfg.timing()), m_index(index), m_decoder(cfg), m_checker(cfg, true)
{
    GRUG_CHECK(index < cfg.channels, "channel " << index << " of " << cfg.channels);
    if (m_cfg.refresh) m_nextRefreshPs = m_t.tRefi;
    m_bankCounts.resize(m_cfg.banks);
    m_openSince.resize(m_cfg.banks, 0);
}

void DramChannel::enqueue(const DramRequest& r)
{
    std::vector<DramAddress> bursts;
    const uint64_t base = m_decoder.burstBase(r.addr);
    const uint64_t n = m_decoder.burstCount(r.addr, r.bytes);
    for (uint64_t i = 0; i < n; ++i) {
        bursts.push_back(m_decoder.decode(base + i * m_decoder.burstBytes()));
        GRUG_CHECK(bursts.back().channel == m_index,
                   "request " << r.id << " spans channels; enqueue it through DramModel");
    }
    enqueueBursts(r, bursts);
}

void DramChannel::enqueueBursts(const DramRequest& r, const std::vector<DramAddress>& bursts)
{
    GRUG_CHECK(canAccept(), "enqueue into a full DRAM queue (channel " << m_index << ")");
    GRUG_CHECK(!bursts.empty(), "request " << r.id << " without bursts");
    GRUG_CHECK(r.arrivalPs >= m_nowPs,
               "request " << r.id << " arrives at " << r.arrivalPs << ", before the channel's time " << m_nowPs);
    const uint64_t seq = m_nextSeq++;
    Pending& p = m_requests[seq];
    p.req = r;
    p.burstsLeft = uint32_t(bursts.size());
    ++m_queuedRequests;
    // Age order is (arrival, enqueue order): insert after every burst that arrived no later.
    auto at = std::upper_bound(m_queue.begin(), m_queue.end(), r.arrivalPs,
                               [](uint64_t a, const Burst& b) { return a < b.arrivalPs; });
    std::vector<Burst> add;
    for (const DramAddress& a : bursts) {
        GRUG_CHECK(a.channel == m_index, "burst of request " << r.id << " for channel " << a.channel);
        Burst b;
        b.request = seq;
        b.arrivalPs = r.arrivalPs;
        b.visiblePs = m_checker.alignUp(r.arrivalPs);
        b.bank = a.bank;
        b.row = a.row;
        add.push_back(b);
    }
    m_queue.insert(at, add.begin(), add.end());
    m_nextValid = false;
}

DramCommand DramChannel::commandFor(const Burst& b) const
{
    const BankState& bank = m_checker.bank(b.bank);
    if (bank.hits(b.row)) return DramCommand::Rd;
    return bank.isOpen() ? DramCommand::Pre : DramCommand::Act;
}

DramChannel::Choice DramChannel::findNext() const
{
    Choice c;
    const bool refresh = m_cfg.refresh;
    if (m_queue.empty() && !refresh) return c;
    uint64_t t = m_queue.empty() ? kNeverPs : m_queue.front().visiblePs; // visibility follows age
    if (refresh) t = std::min(t, m_nextRefreshPs);
    // Nothing can issue before the command bus frees, nor before time already
    // committed (a request enqueued at that very time may still use its edge).
    t = std::max({t, m_checker.commandBusFree(), m_checker.alignUp(m_nowPs)});
    const bool frFcfs = m_cfg.scheduler == DramScheduler::FrFcfs;
    std::vector<size_t>& pick = m_pick;
    for (;;) {
        if (refresh && m_nextRefreshPs <= t) {
            c.found = true;
            c.cmd = m_checker.anyOpen() ? DramCommand::PreAll : DramCommand::Ref;
            c.t = m_checker.earliest(c.cmd, 0, t);
            return c;
        }
        // Each bank's choice among the bursts visible at t.
        pick.assign(m_cfg.banks, kNone);
        uint64_t nextVisible = kNeverPs;
        for (size_t i = 0; i < m_queue.size(); ++i) {
            const Burst& b = m_queue[i];
            if (b.visiblePs > t) {
                nextVisible = b.visiblePs;
                break;
            }
            if (pick[b.bank] == kNone) {
                pick[b.bank] = i;
            } else if (frFcfs && m_checker.bank(b.bank).hits(b.row) &&
                       !m_checker.bank(b.bank).hits(m_queue[pick[b.bank]].row)) {
                pick[b.bank] = i; // the oldest row hit beats an older miss
            }
        }
        // The command bus grants one ready command.
        uint64_t nextReady = kNeverPs;
        for (uint32_t bank = 0; bank < m_cfg.banks; ++bank) {
            if (pick[bank] == kNone) continue;
            const size_t i = pick[bank];
            const DramCommand cmd = commandFor(m_queue[i]);
            const uint64_t ready = m_checker.earliest(cmd, bank, t);
            if (ready > t) {
                nextReady = std::min(nextReady, ready);
                continue;
            }
            // Lower rank wins: FR-FCFS puts reads first (keeps the data bus busy), then age.
            const auto rank = [frFcfs](DramCommand k, size_t age) {
                return std::make_pair(frFcfs && k != DramCommand::Rd ? 1 : 0, age);
            };
            if (!c.found || rank(cmd, i) < rank(c.cmd, c.burst)) {
                c.found = true;
                c.cmd = cmd;
                c.t = t;
                c.bank = bank;
                c.burst = i;
            }
        }
        if (c.found) return c;
        uint64_t next = std::min(nextReady, nextVisible);
        if (refresh) next = std::min(next, m_nextRefreshPs);
        GRUG_CHECK(next != kNeverPs && next > t, "DRAM scheduler cannot make progress at " << t);
        t = next;
    }
}

// Closed page: precharge after the access, unless the same request reads this
// row again next (a multi-burst request in one bank is one access).
bool DramChannel::autoPrecharge(size_t burst) const
{
    if (m_cfg.pagePolicy == DramPagePolicy::Open) return false;
    const Burst& b = m_queue[burst];
    for (size_t i = 0; i < m_queue.size(); ++i)
        if (i != burst && m_queue[i].request == b.request && m_queue[i].bank == b.bank && m_queue[i].row == b.row)
            return false;
    return true;
}

const DramChannel::Choice& DramChannel::nextCommand() const
{
    if (!m_nextValid) {
        m_next = findNext();
        m_nextValid = true;
    }
    return m_next;
}

void DramChannel::commit(const Choice& c)
{
    m_nextValid = false;
    if (c.cmd == DramCommand::PreAll || c.cmd == DramCommand::Ref) {
        if (c.cmd == DramCommand::PreAll)
            for (uint32_t k = 0; k < m_cfg.banks; ++k)
                if (m_checker.bank(k).isOpen()) m_active.add(m_openSince[k], c.t);
        if (c.cmd == DramCommand::Ref) m_active.add(c.t, c.t + m_t.tRfc);
        m_checker.insert(c.cmd, 0, c.t);
        if (c.cmd == DramCommand::Ref) {
            ++m_stats.refreshes;
            m_nextRefreshPs += m_t.tRefi;
        }
        return;
    }
    Burst& b = m_queue[c.burst];
    const uint64_t seq = b.request; // b dies with the erase below
    Pending& p = m_requests.at(seq);
    if (!b.started) {
        b.started = true;
        const BankState& bank = m_checker.bank(c.bank);
        DramBankCounts& bc = m_bankCounts[c.bank];
        switch (c.cmd) {
        case DramCommand::Rd:
            ++m_stats.rowHits;
            ++bc.rowHits;
            break;
        case DramCommand::Pre:
            ++m_stats.rowMisses;
            ++bc.rowMisses;
            if (bank.nextPre() > b.visiblePs) ++m_stats.bankConflicts;
            break;
        default:
            ++m_stats.rowEmpties;
            ++bc.rowEmpties;
            if (bank.nextAct() > b.visiblePs) ++m_stats.bankConflicts;
            break;
        }
    }
    if (!p.started) {
        p.started = true;
        m_stats.addQueueDelay(c.t - p.req.arrivalPs);
    }
    if (c.cmd != DramCommand::Rd) {
        if (c.cmd == DramCommand::Pre) m_active.add(m_openSince[c.bank], c.t);
        m_checker.insert(c.cmd, c.bank, c.t, b.row);
        if (c.cmd == DramCommand::Act) m_openSince[c.bank] = c.t;
        return;
    }
    m_checker.insert(c.cmd, c.bank, c.t, b.row, autoPrecharge(c.burst));
    if (!m_checker.bank(c.bank).isOpen()) // closed by auto-precharge, tRP before its next ACT
        m_active.add(m_openSince[c.bank], m_checker.bank(c.bank).nextAct() - m_t.tRp);
    m_queue.erase(m_queue.begin() + std::ptrdiff_t(c.burst));
    ++m_stats.bursts;
    ++m_bankCounts[c.bank].bursts;
    m_stats.bytes += m_cfg.burstBytes;
    m_stats.dataBusBusyPs += m_t.tBurst;
    p.finishPs = std::max(p.finishPs, c.t + m_t.tCl + m_t.tBurst);
    if (--p.burstsLeft == 0) {
        m_finishing.insert({p.finishPs, seq});
        --m_queuedRequests;
        ++m_stats.reads;
        m_stats.queueOccupancyPs += c.t - p.req.arrivalPs;
        m_stats.addLatency(p.finishPs - p.req.arrivalPs);
    }
}

uint64_t DramChannel::activeResidencyPs(uint64_t endPs) const
{
    IntervalUnion u = m_active;
    for (uint32_t k = 0; k < m_cfg.banks; ++k)
        if (m_checker.bank(k).isOpen()) u.add(m_openSince[k], std::max(endPs, m_openSince[k]));
    return u.length(endPs);
}

uint64_t DramChannel::nextEventPs() const
{
    uint64_t next = m_finishing.empty() ? kNeverPs : m_finishing.begin()->first;
    // Refresh alone needs no wake-up: an idle channel catches up on its next advance.
    if (!m_queue.empty()) next = std::min(next, nextCommand().t);
    return next;
}

void DramChannel::advanceTo(uint64_t nowPs, std::vector<DramCompletion>& done)
{
    GRUG_CHECK(nowPs >= m_nowPs, "DRAM channel time moves back from " << m_nowPs << " to " << nowPs);
    for (;;) {
        const Choice c = nextCommand();
        if (!c.found || c.t > nowPs) break;
        commit(c);
    }
    m_nowPs = nowPs;
    uint64_t settled = nowPs; // nothing added later starts before an open bank's ACT
    for (uint32_t k = 0; k < m_cfg.banks; ++k)
        if (m_checker.bank(k).isOpen()) settled = std::min(settled, m_openSince[k]);
    m_active.settle(settled);
    // In finish order, ties in enqueue order.
    while (!m_finishing.empty() && m_finishing.begin()->first <= nowPs) {
        const auto it = m_requests.find(m_finishing.begin()->second);
        m_finishing.erase(m_finishing.begin());
        const Pending& p = it->second;
        done.push_back({p.req.id, p.req.source, p.req.arrivalPs, p.finishPs});
        m_requests.erase(it);
    }
}

} // namespace grug
