// The RoCoBaCh address split; see AddressDecoder.h for the bit order.
#include "AddressDecoder.h"

#include "geometry/Error.h"

namespace grug {

namespace {

uint32_t log2Exact(uint64_t v)
{
    GRUG_CHECK(v != 0 && (v & (v - 1)) == 0, "not a power of two: " << v);
    uint32_t bits = 0;
    while ((uint64_t(1) << bits) < v) ++bits;
    return bits;
}

} // namespace

AddressDecoder::AddressDecoder(const DramConfig& cfg)
    : m_offsetBits(log2Exact(cfg.burstBytes)),
      m_channelBits(log2Exact(cfg.channels)),
      m_bankBits(log2Exact(cfg.banks)),
      m_columnBits(log2Exact(cfg.rowBytes / cfg.burstBytes)),
      m_channelMask((uint64_t(1) << m_channelBits) - 1),
      m_bankMask((uint64_t(1) << m_bankBits) - 1),
      m_columnMask((uint64_t(1) << m_columnBits) - 1)
{
    GRUG_CHECK(m_offsetBits + m_channelBits + m_bankBits + m_columnBits < 64, "address fields exceed 64 bits");
}

DramAddress AddressDecoder::decode(uint64_t addr) const
{
    DramAddress a;
    uint64_t v = addr >> m_offsetBits;
    a.channel = uint32_t(v & m_channelMask);
    v >>= m_channelBits;
    a.bank = uint32_t(v & m_bankMask);
    v >>= m_bankBits;
    a.column = uint32_t(v & m_columnMask);
    a.row = v >> m_columnBits;
    return a;
}

uint64_t AddressDecoder::encode(const DramAddress& a) const
{
    GRUG_CHECK(a.channel <= m_channelMask && a.bank <= m_bankMask && a.column <= m_columnMask,
               "DRAM address field out of range: channel " << a.channel << " bank " << a.bank << " column "
                                                           << a.column);
    uint64_t v = a.row;
    v = (v << m_columnBits) | a.column;
    v = (v << m_bankBits) | a.bank;
    v = (v << m_channelBits) | a.channel;
    return v << m_offsetBits;
}

uint64_t AddressDecoder::burstCount(uint64_t addr, uint32_t bytes) const
{
    GRUG_CHECK(bytes > 0, "empty DRAM request at " << addr);
    const uint64_t first = addr >> m_offsetBits;
    const uint64_t last = (addr + bytes - 1) >> m_offsetBits;
    return last - first + 1;
}

} // namespace grug
