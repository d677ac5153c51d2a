// Physical address -> (channel, bank, row, column), a pure bit-field split.
//
// The split follows a DRAMsim3-style mapping string (DramConfig::addressMapping):
// six two-letter fields written from the most significant bits down, over the
// burst-offset bits:
//   ch channel, ra rank (one rank: no bits), bg bank group, ba bank in its group,
//   ro row, co column (in bursts, within the row).
// Each field is log2 of its count wide (ro: log2(rows), or every bit above the
// other fields when no field above it has bits). Bits above the top field are the
// row's high bits, so the split is a bijection. The bank is bg:ba (group major).
//
// The default "rarocobgbach" is row:column:bank:channel from the top (RoCoBaCh in
// Ramulator's naming): consecutive bursts go to consecutive channels, then banks,
// then along the row, so a sequential stream spreads over every channel and bank
// before it reuses one, and revisits an open row after channels * banks bursts.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "DramConfig.h"
#include "DramTypes.h"

namespace grug {

// What is wrong with dram.address_mapping, if anything: the string is not six
// distinct fields of ch, ra, bg, ba, ro, co, or needs dram.rows. The message, and
// the value it got (" (got ...)", or empty).
struct AddressMappingProblem {
    std::string message, got;
};
std::optional<AddressMappingProblem> addressMappingProblem(const DramConfig& cfg);
// Throws InputError "dram.address_mapping: MESSAGE (got ...)" for that problem.
void validateAddressMapping(const DramConfig& cfg);

class AddressDecoder {
public:
    explicit AddressDecoder(const DramConfig& cfg);

    DramAddress decode(uint64_t addr) const;
    // The burst-aligned address of a decoded location: decode(encode(a)) == a.
    uint64_t encode(const DramAddress& a) const;
    uint32_t channelOf(uint64_t addr) const
    {
        return uint32_t((addr >> (m_offsetBits + m_field[kCh].shift)) & m_field[kCh].mask);
    }

    uint64_t burstBytes() const { return uint64_t(1) << m_offsetBits; }
    uint64_t burstBase(uint64_t addr) const { return addr & ~(burstBytes() - 1); }
    // Bursts covering [addr, addr + bytes); bytes > 0.
    uint64_t burstCount(uint64_t addr, uint32_t bytes) const;

private:
    enum Kind { kCh, kRa, kBg, kBa, kRo, kCo, kKinds };
    struct Field {
        uint32_t shift = 0; // above the burst offset
        uint32_t width = 0;
        uint64_t mask = 0;
    };
    uint64_t get(uint64_t v, Kind k) const { return (v >> m_field[k].shift) & m_field[k].mask; }

    uint32_t m_offsetBits = 0;
    uint32_t m_totalBits = 0; // of all six fields
    std::array<Field, kKinds> m_field{};
};

} // namespace grug
