// Channel-level constraints on top of the banks' own; see TimingChecker.h.
#include "TimingChecker.h"

#include <algorithm>

#include "geometry/Error.h"

namespace grug {

TimingChecker::TimingChecker(const DramConfig& cfg, bool commandBus)
    : m_t(cfg.timing()), m_commandBus(commandBus), m_banks(cfg.banks), m_banksPerGroup(cfg.banksPerGroup()),
      m_actGroupFree(cfg.bankGroups, 0), m_rdGroupFree(cfg.bankGroups, 0)
{
}

bool TimingChecker::anyOpen() const
{
    return std::any_of(m_banks.begin(), m_banks.end(), [](const BankState& b) { return b.isOpen(); });
}

uint64_t TimingChecker::earliest(DramCommand cmd, uint32_t bank, uint64_t notBefore) const
{
    uint64_t t = notBefore;
    if (m_commandBus) t = std::max(t, m_cmdBusFree);
    switch (cmd) {
    case DramCommand::Act: {
        // The fifth ACT waits for the window that starts at the fourth-last one.
        const uint64_t faw = m_t.tFaw && m_actCount >= 4 ? m_lastActs[m_actCount % 4] + m_t.tFaw : 0;
        return std::max(
            {t, m_banks[bank].nextAct(), m_refreshUntil, m_actFree, m_actGroupFree[bank / m_banksPerGroup], faw});
    }
    case DramCommand::Rd:
        return std::max({t, m_banks[bank].nextRd(), m_rdBusFree, m_rdGroupFree[bank / m_banksPerGroup]});
    case DramCommand::Pre:
        return std::max(t, m_banks[bank].nextPre());
    case DramCommand::PreAll:
        for (const BankState& b : m_banks)
            if (b.isOpen()) t = std::max(t, b.nextPre());
        return t;
    case DramCommand::Ref:
        for (const BankState& b : m_banks) t = std::max(t, b.nextAct());
        return std::max(t, m_refreshUntil);
    }
    GRUG_CHECK(false, "unknown DRAM command");
    return t;
}

void TimingChecker::insert(DramCommand cmd, uint32_t bank, uint64_t t, uint64_t row, bool autoPrecharge)
{
    GRUG_CHECK(t % m_t.tCk == 0, "DRAM command off the clock grid at " << t);
    GRUG_CHECK(t >= earliest(cmd, bank, 0), "DRAM command at " << t << " violates timing");
    if (m_commandBus) m_cmdBusFree = t + m_t.tCk;
    switch (cmd) {
    case DramCommand::Act:
        m_banks[bank].activate(t, row, m_t);
        m_actFree = t + m_t.tRrdS;
        m_actGroupFree[bank / m_banksPerGroup] = t + m_t.tRrdL;
        m_lastActs[m_actCount++ % 4] = t;
        break;
    case DramCommand::Rd:
        m_banks[bank].read(t, autoPrecharge, m_t);
        m_rdBusFree = t + m_t.tRdToRd;
        m_rdGroupFree[bank / m_banksPerGroup] = t + m_t.tRdToRdBg;
        break;
    case DramCommand::Pre:
        m_banks[bank].precharge(t, m_t);
        break;
    case DramCommand::PreAll:
        for (BankState& b : m_banks)
            if (b.isOpen()) b.precharge(t, m_t);
        break;
    case DramCommand::Ref:
        GRUG_CHECK(!anyOpen(), "REF with an open bank");
        m_refreshUntil = t + m_t.tRfc;
        break;
    }
}

} // namespace grug
