// The backlog in front of the controller model; see DramFrontEnd.h.
#include "DramFrontEnd.h"

#include <algorithm>

namespace grug {

void DramFrontEnd::admit(uint64_t nowPs)
{
    while (!m_backlog.empty() && m_backlog.front().arrivalPs <= nowPs &&
           m_model.canAccept(m_backlog.front().addr, m_backlog.front().bytes)) {
        DramRequest r = m_backlog.front();
        m_backlog.pop_front();
        r.arrivalPs = nowPs;
        m_model.enqueue(r);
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
    if (!m_backlog.empty() && m_backlog.front().arrivalPs > nowPs) next = std::min(next, m_backlog.front().arrivalPs);
    return next;
}

} // namespace grug
