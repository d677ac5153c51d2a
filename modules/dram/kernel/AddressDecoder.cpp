// The mapping-string address split; see AddressDecoder.h for the field rules.
#include "AddressDecoder.h"

#include <optional>

#include "geometry/Error.h"

namespace grug {

namespace {

constexpr const char* kNames[] = {"ch", "ra", "bg", "ba", "ro", "co"};

uint32_t log2Exact(uint64_t v)
{
    GRUG_CHECK(v != 0 && (v & (v - 1)) == 0, "not a power of two: " << v);
    uint32_t bits = 0;
    while ((uint64_t(1) << bits) < v) ++bits;
    return bits;
}

// Field kinds from the most significant down; -1 entries mean a bad string.
std::array<int, 6> parseMapping(const std::string& m)
{
    std::array<int, 6> order{};
    order.fill(-1);
    if (m.size() != 12) return order;
    for (size_t i = 0; i < 6; ++i) {
        const std::string f = m.substr(2 * i, 2);
        for (int k = 0; k < 6; ++k)
            if (f == kNames[k]) order[i] = k;
        for (size_t j = 0; j < i; ++j)
            if (order[j] == order[i]) order[i] = -1;
    }
    return order;
}

std::array<uint32_t, 6> fieldWidths(const DramConfig& cfg, const std::array<int, 6>& order)
{
    std::array<uint32_t, 6> width{};
    width[0] = log2Exact(cfg.channels);
    width[1] = 0; // one rank
    width[2] = log2Exact(cfg.bankGroups);
    width[3] = log2Exact(cfg.banksPerGroup());
    width[5] = log2Exact(cfg.rowBytes / cfg.burstBytes);
    // The row field takes every bit above the others when no field above it has bits.
    bool top = true;
    for (int k : order) {
        if (k == 4) break;
        if (width[size_t(k)] != 0) top = false;
    }
    width[4] = top ? 0 : (cfg.rows ? log2Exact(cfg.rows) : ~0u);
    return width;
}

} // namespace

std::optional<AddressMappingProblem> addressMappingProblem(const DramConfig& cfg)
{
    const std::array<int, 6> order = parseMapping(cfg.addressMapping);
    for (int k : order)
        if (k < 0)
            return AddressMappingProblem{"must be six distinct two-letter fields of ch, ra, bg, ba, ro, co, most "
                                         "significant first, e.g. \"rarocobgbach\"",
                                         " (got \"" + cfg.addressMapping + "\")"};
    if (fieldWidths(cfg, order)[4] == ~0u)
        return AddressMappingProblem{"fields with bits lie above ro in \"" + cfg.addressMapping +
                                         "\", so dram.rows must give the row count",
                                     ""};
    return std::nullopt;
}

void validateAddressMapping(const DramConfig& cfg)
{
    if (const auto p = addressMappingProblem(cfg)) throw InputError("dram.address_mapping: " + p->message + p->got);
}

AddressDecoder::AddressDecoder(const DramConfig& cfg) : m_offsetBits(log2Exact(cfg.burstBytes))
{
    validateAddressMapping(cfg);
    const std::array<int, 6> order = parseMapping(cfg.addressMapping);
    const std::array<uint32_t, 6> width = fieldWidths(cfg, order);
    uint32_t shift = 0;
    for (int i = 5; i >= 0; --i) {
        Field& f = m_field[size_t(order[size_t(i)])];
        f.shift = shift;
        f.width = width[size_t(order[size_t(i)])];
        f.mask = (uint64_t(1) << f.width) - 1;
        shift += f.width;
    }
    m_totalBits = shift;
    GRUG_CHECK(m_offsetBits + m_totalBits < 64, "address fields exceed 64 bits");
}

DramAddress AddressDecoder::decode(uint64_t addr) const
{
    const uint64_t v = addr >> m_offsetBits;
    DramAddress a;
    a.channel = uint32_t(get(v, kCh));
    a.bank = uint32_t((get(v, kBg) << m_field[kBa].width) | get(v, kBa));
    a.column = uint32_t(get(v, kCo));
    a.row = get(v, kRo) | ((v >> m_totalBits) << m_field[kRo].width);
    return a;
}

uint64_t AddressDecoder::encode(const DramAddress& a) const
{
    const uint64_t bank = a.bank;
    GRUG_CHECK(a.channel <= m_field[kCh].mask && (bank >> m_field[kBa].width) <= m_field[kBg].mask &&
                   a.column <= m_field[kCo].mask,
               "DRAM address field out of range: channel " << a.channel << " bank " << a.bank << " column "
                                                           << a.column);
    const auto put = [this](Kind k, uint64_t value) { return (value & m_field[k].mask) << m_field[k].shift; };
    uint64_t v = put(kCh, a.channel) | put(kBg, bank >> m_field[kBa].width) | put(kBa, bank) | put(kCo, a.column) |
                 put(kRo, a.row) | ((a.row >> m_field[kRo].width) << m_totalBits);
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
