// Routing requests to channels and joining their pieces; see DramModel.h.
#include "DramModel.h"

#include <algorithm>

#include "geometry/Error.h"

namespace grug {

DramModel::DramModel(const DramConfig& cfg) : m_cfg(cfg.validated()), m_decoder(cfg)
{
    switch (m_cfg.model) {
    case DramModelKind::Banked:
        for (uint32_t c = 0; c < m_cfg.channels; ++c) m_channels.push_back(std::make_unique<DramChannel>(m_cfg, c));
        break;
    case DramModelKind::Fixed:
        m_fixed = std::make_unique<FixedDram>(m_cfg);
        break;
    }
}

bool DramModel::canAccept(uint64_t addr, uint32_t bytes) const
{
    if (m_fixed) return m_fixed->canAccept();
    const uint64_t base = m_decoder.burstBase(addr);
    const uint64_t n = std::min<uint64_t>(m_decoder.burstCount(addr, std::max<uint32_t>(bytes, 1)), m_cfg.channels);
    for (uint64_t i = 0; i < n; ++i)
        if (!m_channels[m_decoder.channelOf(base + i * m_decoder.burstBytes())]->canAccept()) return false;
    return true;
}

void DramModel::enqueue(const DramRequest& r)
{
    if (m_fixed) {
        m_fixed->enqueue(r);
        return;
    }
    GRUG_CHECK(m_open.count(r.id) == 0, "DRAM request id " << r.id << " is already outstanding");
    std::vector<std::vector<DramAddress>> perChannel(m_cfg.channels);
    const uint64_t base = m_decoder.burstBase(r.addr);
    const uint64_t n = m_decoder.burstCount(r.addr, r.bytes);
    for (uint64_t i = 0; i < n; ++i) {
        const DramAddress a = m_decoder.decode(base + i * m_decoder.burstBytes());
        perChannel[a.channel].push_back(a);
    }
    Open& o = m_open[r.id];
    o.firstEntryPs = r.arrivalPs;
    for (uint32_t c = 0; c < m_cfg.channels; ++c) {
        if (perChannel[c].empty()) continue;
        m_channels[c]->enqueueBursts(r, perChannel[c]);
        ++o.piecesLeft;
    }
}

uint64_t DramModel::channelMask(uint64_t addr, uint32_t bytes) const
{
    if (m_fixed) return 1;
    const uint64_t base = m_decoder.burstBase(addr);
    const uint64_t n = m_decoder.burstCount(addr, std::max<uint32_t>(bytes, 1));
    uint64_t mask = 0;
    for (uint64_t i = 0; i < n; ++i) mask |= uint64_t(1) << m_decoder.channelOf(base + i * m_decoder.burstBytes());
    return mask;
}

void DramModel::open(const DramRequest& r)
{
    GRUG_CHECK(!m_fixed, "per-channel admission needs the banked model");
    GRUG_CHECK(m_open.count(r.id) == 0, "DRAM request id " << r.id << " is already outstanding");
    const uint64_t mask = channelMask(r.addr, r.bytes);
    Open& o = m_open[r.id];
    for (uint32_t c = 0; c < m_cfg.channels; ++c) o.piecesLeft += uint32_t(mask >> c & 1);
}

void DramModel::enqueuePiece(const DramRequest& r, uint32_t channel)
{
    auto it = m_open.find(r.id);
    GRUG_CHECK(it != m_open.end(), "piece of a DRAM request " << r.id << " that was not opened");
    std::vector<DramAddress>& bursts = m_pieceScratch;
    bursts.clear();
    const uint64_t base = m_decoder.burstBase(r.addr);
    const uint64_t n = m_decoder.burstCount(r.addr, r.bytes);
    for (uint64_t i = 0; i < n; ++i) {
        const DramAddress a = m_decoder.decode(base + i * m_decoder.burstBytes());
        if (a.channel == channel) bursts.push_back(a);
    }
    m_channels.at(channel)->enqueueBursts(r, bursts);
    it->second.firstEntryPs = std::min(it->second.firstEntryPs, r.arrivalPs);
}

uint64_t DramModel::nextEventPs() const
{
    if (m_fixed) return m_fixed->nextEventPs();
    uint64_t next = kNeverPs;
    for (const auto& ch : m_channels) next = std::min(next, ch->nextEventPs());
    return next;
}

void DramModel::advanceTo(uint64_t nowPs, std::vector<DramCompletion>& done)
{
    const size_t first = done.size();
    if (m_fixed) {
        m_fixed->advanceTo(nowPs, done);
    } else {
        m_scratch.clear();
        for (const auto& ch : m_channels) ch->advanceTo(nowPs, m_scratch);
        for (const DramCompletion& piece : m_scratch) {
            auto it = m_open.find(piece.id);
            GRUG_CHECK(it != m_open.end(), "completion of unknown DRAM request " << piece.id);
            it->second.finishPs = std::max(it->second.finishPs, piece.finishPs);
            if (--it->second.piecesLeft > 0) continue;
            done.push_back({piece.id, piece.source, it->second.firstEntryPs, it->second.finishPs});
            m_open.erase(it);
        }
    }
    for (size_t i = first; i < done.size(); ++i) {
        ++m_requestStats.reads;
        m_requestStats.addLatency(done[i].finishPs - done[i].arrivalPs);
    }
    std::sort(done.begin() + std::ptrdiff_t(first), done.end(), [](const DramCompletion& a, const DramCompletion& b) {
        return a.finishPs != b.finishPs ? a.finishPs < b.finishPs : a.id < b.id;
    });
}

DramStats DramModel::stats() const
{
    DramStats s;
    if (m_fixed) return m_fixed->stats();
    for (const auto& ch : m_channels) s += ch->stats();
    s.reads = m_requestStats.reads;
    s.totalLatencyPs = m_requestStats.totalLatencyPs;
    s.maxLatencyPs = m_requestStats.maxLatencyPs;
    return s;
}

} // namespace grug
