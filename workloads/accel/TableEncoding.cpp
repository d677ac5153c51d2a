#include "accel/TableEncoding.h"

#include <algorithm>
#include <vector>

#include "geometry/Error.h"

namespace grug {

const char* tableEncodingName(TableEncoding e)
{
    switch (e) {
    case TableEncoding::Direct:
        return "direct";
    case TableEncoding::Brick:
        return "brick";
    case TableEncoding::BrickKd:
        return "brick_kd";
    }
    return "?";
}

TableLayout TableLayout::of(const GridSpace& g, TableEncoding e, int brickLog2, uint64_t recordCount)
{
    TableLayout t;
    t.encoding = e;
    if (e == TableEncoding::Direct) return t;
    if (brickLog2 < kMinBrickLog2 || brickLog2 > kMaxBrickLog2)
        throw InputError("table brick of 2^" + std::to_string(brickLog2) + " cells per edge is outside 2^" +
                         std::to_string(kMinBrickLog2) + "..2^" + std::to_string(kMaxBrickLog2));
    t.brickLog2 = brickLog2;
    for (int a = 0; a < 3; ++a) t.bricks[a] = (g.cells[a] + t.brickEdge() - 1) >> brickLog2;
    if (e == TableEncoding::BrickKd) {
        t.recordBits = 1;
        while (t.recordBits < 32 && (uint64_t(1) << t.recordBits) < recordCount) ++t.recordBits;
    }
    return t;
}

TableLayout TableLayout::fromWord(uint32_t word, const GridSpace& g)
{
    const uint32_t e = word & 0xFFu;
    if (e == uint32_t(TableEncoding::Direct)) {
        GRUG_CHECK(word == 0, "table encoding word 0x" << std::hex << word << " of a direct table");
        return {};
    }
    GRUG_CHECK(e == uint32_t(TableEncoding::Brick) || e == uint32_t(TableEncoding::BrickKd),
               "unknown table encoding " << e);
    TableLayout t = of(g, TableEncoding(e), int((word >> 8) & 0xFFu));
    t.recordBits = int((word >> 16) & 0xFFu);
    return t;
}

namespace {

// A 128-bit little-endian bit string.
struct Bits128 {
    uint8_t* out = nullptr;
    const uint8_t* in = nullptr;
    void put(int pos, int n, uint64_t v)
    {
        for (int i = 0; i < n; ++i)
            if ((v >> i) & 1u) out[(pos + i) >> 3] |= uint8_t(1u << ((pos + i) & 7));
    }
    uint64_t get(int pos, int n) const
    {
        uint64_t v = 0;
        for (int i = 0; i < n; ++i) v |= uint64_t((in[(pos + i) >> 3] >> ((pos + i) & 7)) & 1u) << i;
        return v;
    }
};

struct TreeWriter {
    Bits128 bits;
    int b = 0, w = 0, pos = 1, leaves = 0;
    bool ok = true;

    void node(std::vector<const BrickBox*> set)
    {
        if (!ok) return;
        if (set.size() == 1) {
            if (pos + 1 > 128) {
                ok = false;
                return;
            }
            ++pos; // flag 0: a leaf
            const int at = 128 - (leaves + 1) * w;
            if (at < pos || (w < 32 && set[0]->record >= (uint64_t(1) << w))) {
                ok = false;
                return;
            }
            bits.put(at, w, set[0]->record);
            ++leaves;
            return;
        }
        // Any plane with every box on one side and boxes on both (a guillotine cut exists:
        // the boxes are the aligned kd tree's leaves restricted to the brick).
        for (int a = 0; a < 3; ++a)
            for (uint32_t p = 1; p < (1u << b); ++p) {
                std::vector<const BrickBox*> lo, hi;
                bool sep = true;
                for (const BrickBox* x : set) {
                    if (x->hi[a] < p)
                        lo.push_back(x);
                    else if (x->lo[a] >= p)
                        hi.push_back(x);
                    else {
                        sep = false;
                        break;
                    }
                }
                if (!sep || lo.empty() || hi.empty()) continue;
                if (pos + 3 + b > 128 - leaves * w) {
                    ok = false;
                    return;
                }
                bits.put(pos, 1, 1);
                bits.put(pos + 1, 2, uint64_t(a));
                bits.put(pos + 3, b, p);
                pos += 3 + b;
                node(std::move(lo));
                node(std::move(hi));
                return;
            }
        GRUG_CHECK(false, "brick_kd: the groups of a brick have no separating plane");
    }
};

// Skips the subtree at pos; returns its leaf count, pos past it.
int skipTree(const Bits128& bits, int b, int& pos)
{
    if (bits.get(pos++, 1) == 0) return 1;
    pos += 2 + b;
    const int l = skipTree(bits, b, pos);
    return l + skipTree(bits, b, pos);
}

} // namespace

bool encodeBrickTree(const BrickBox* boxes, size_t n, int brickLog2, int recordBits, uint8_t out[16])
{
    std::fill(out, out + 16, uint8_t(0));
    TreeWriter t;
    t.bits.out = out;
    t.b = brickLog2;
    t.w = recordBits;
    std::vector<const BrickBox*> all;
    for (size_t i = 0; i < n; ++i) all.push_back(&boxes[i]);
    t.bits.put(0, 1, 1); // inline
    t.node(std::move(all));
    if (!t.ok || t.pos > 128 - t.leaves * t.w) { // the tree ran into the records
        std::fill(out, out + 16, uint8_t(0));
        return false;
    }
    return true;
}

uint32_t decodeBrickTree(const uint8_t entry[16], int brickLog2, int recordBits, const uint32_t local[3])
{
    Bits128 bits;
    bits.in = entry;
    GRUG_CHECK(bits.get(0, 1) == 1, "brick_kd: decoding a block pointer as a tree");
    int pos = 1, leaf = 0;
    while (bits.get(pos, 1) == 1) {
        const int a = int(bits.get(pos + 1, 2));
        const uint32_t p = uint32_t(bits.get(pos + 3, brickLog2));
        pos += 3 + brickLog2;
        if (local[a] >= p) leaf += skipTree(bits, brickLog2, pos); // past the first child
    }
    return uint32_t(bits.get(128 - (leaf + 1) * recordBits, recordBits));
}

std::string TableLayout::name() const
{
    if (encoding == TableEncoding::Direct) return "direct";
    return std::string(tableEncodingName(encoding)) + std::to_string(brickEdge());
}

} // namespace grug
