// Physical address -> (channel, bank, row, column), a pure bit-field split.
//
// Fields, most significant first:
//   | row | column | bank | channel | burst offset |
// Consecutive bursts go to consecutive channels, then to consecutive banks of a
// channel, then along the row (the column, in bursts), and only then to the next
// row: row:column:bank:channel from the top, a RoCoBaCh map in Ramulator's naming.
// A sequential stream therefore spreads over every channel and bank before it
// reuses one, and revisits an open row after channels * banks bursts.
#pragma once

#include <cstdint>

#include "DramConfig.h"
#include "DramTypes.h"

namespace grug {

class AddressDecoder {
public:
    explicit AddressDecoder(const DramConfig& cfg);

    DramAddress decode(uint64_t addr) const;
    // The burst-aligned address of a decoded location: decode(encode(a)) == a.
    uint64_t encode(const DramAddress& a) const;
    uint32_t channelOf(uint64_t addr) const { return uint32_t((addr >> m_offsetBits) & m_channelMask); }

    uint64_t burstBytes() const { return uint64_t(1) << m_offsetBits; }
    uint64_t burstBase(uint64_t addr) const { return addr & ~(burstBytes() - 1); }
    // Bursts covering [addr, addr + bytes); bytes > 0.
    uint64_t burstCount(uint64_t addr, uint32_t bytes) const;

private:
    uint32_t m_offsetBits = 0;
    uint32_t m_channelBits = 0;
    uint32_t m_bankBits = 0;
    uint32_t m_columnBits = 0;
    uint64_t m_channelMask = 0;
    uint64_t m_bankMask = 0;
    uint64_t m_columnMask = 0;
};

} // namespace grug
