// The backlog in front of the controller model; see DramFrontEnd.h.
#include "DramFrontEnd.h"

#include <algorithm>

namespace grug {

DramFrontEnd::DramFrontEnd(const DramConfig& cfg)
    : m_model(cfg), m_perChannel(cfg.backlog == DramBacklog::PerChannel && cfg.model == DramModelKind::Banked)
{
    const size_t n = cfg.model == DramModelKind::Banked ? cfg.channels : 1;
    m_backlogStats.resize(n);
    if (m_perChannel) m_queues.resize(n);
}

void DramFrontEnd::push(const DramRequest& r)
{
    const uint64_t mask = m_model.channelMask(r.addr, r.bytes);
    if (!m_perChannel) {
        m_backlog.push_back({r, mask});
        return;
    }
    m_model.open(r);
    for (size_t c = 0; c < m_queues.size(); ++c)
        if (mask >> c & 1) {
            m_queues[c].push_back(r);
            ++m_waitingPieces;
        }
}

void DramFrontEnd::count(uint64_t channels, uint64_t waitPs)
{
    for (size_t c = 0; c < m_backlogStats.size(); ++c) {
        if (!(channels >> c & 1)) continue;
        DramBacklogStats& s = m_backlogStats[c];
        ++s.admitted;
        s.waited += waitPs > 0;
        s.totalWaitPs += waitPs;
        s.maxWaitPs = std::max(s.maxWaitPs, waitPs);
    }
}

void DramFrontEnd::admit(uint64_t nowPs)
{
    if (!m_perChannel) {
        while (!m_backlog.empty() && m_backlog.front().req.arrivalPs <= nowPs &&
               m_model.canAccept(m_backlog.front().req.addr, m_backlog.front().req.bytes)) {
            const Waiting w = m_backlog.front();
            m_backlog.pop_front();
            count(w.channels, nowPs - w.req.arrivalPs);
            DramRequest r = w.req;
            r.arrivalPs = nowPs;
            m_model.enqueue(r);
        }
        return;
    }
    for (uint32_t c = 0; c < m_queues.size(); ++c) {
        std::deque<DramRequest>& q = m_queues[c];
        while (!q.empty() && q.front().arrivalPs <= nowPs && m_model.channel(c).canAccept()) {
            DramRequest r = q.front();
            q.pop_front();
            --m_waitingPieces;
            count(uint64_t(1) << c, nowPs - r.arrivalPs);
            r.arrivalPs = nowPs;
            m_model.enqueuePiece(r, c);
        }
    }
}

void DramFrontEnd::step(uint64_t nowPs, std::vector<DramCompletion>& done)
{
    admit(nowPs);
    advance(nowPs, done);
    admit(nowPs);
}

uint64_t DramFrontEnd::nextEventPs(uint64_t nowPs) const
{
    uint64_t next = m_model.nextEventPs();
    if (!m_backlog.empty() && m_backlog.front().req.arrivalPs > nowPs)
        next = std::min(next, m_backlog.front().req.arrivalPs);
    for (const std::deque<DramRequest>& q : m_queues)
        if (!q.empty() && q.front().arrivalPs > nowPs) next = std::min(next, q.front().arrivalPs);
    return next;
}

} // namespace grug
