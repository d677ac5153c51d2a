// How the GrUG hash table maps a cell to its group record (build.grug.table).
//
//   direct (default, the paper's): one 4-byte record index per cell, nx * ny * nz
//          entries in region hash_table, at hash(cx, cy, cz) * 4. One read per lookup.
//   brick  a two-level table over bricks of B^3 cells (B = 2^brickLog2,
//          build.grug.table_brick). The grid is cut into bx * by * bz bricks,
//          b_a = ceil(n_a / B) (bricks at the max faces of a bounds grid are partial).
//          Level 1 (region table_bricks): one 4-byte entry per brick, at
//            ((cx >> b) * by + (cy >> b)) * bz + (cz >> b), times 4;
//          an entry with bit 31 set is a uniform brick (every cell of it inside the
//          grid names the same group) and its bits 0..30 are that record index: the
//          lookup is done in ONE read. Otherwise the entry is the index s of the
//          brick's block in level 2 (region table_cells): B^3 4-byte record indices,
//          the cell at
//            ((s << 3b) | (cx & (B-1)) << 2b | (cy & (B-1)) << b | (cz & (B-1))) * 4,
//          a second read that depends on the first. Only non-uniform bricks have a
//          block, so the table grows with the group boundaries that cut bricks, not
//          with the cells. Block entries of a partial brick's cells outside the grid
//          hold kNoRecordEntry and are never read (the DDA never names such a cell).
//   brick_kd  the same bricks and level 2, but a 16-byte level-1 entry that also holds,
//          inline, the brick's partition into groups when it is small: the groups'
//          aligned kd splits restricted to the brick form a small kd tree whose leaves
//          are the groups meeting the brick (each group is a box). Lookups end at the
//          entry (ONE read) unless the tree does not fit; only those bricks get a block.
//          Entry (128 bits, little-endian, bit i of the 16 bytes read as one number):
//            bit 0 = 1: inline. From bit 1, the tree in pre-order: a node is 1 bit (1 =
//              split, 0 = leaf); a split then has its axis (2 bits) and plane p (b bits,
//              1..B-1: cells with low bits < p go to the first child, the rest to the
//              second), followed by its two subtrees. Leaf i (in pre-order) names record
//              bits [128 - (i + 1) W, 128 - i W), W = recordBits (bits of the largest
//              record index). A uniform brick is the tree of one leaf.
//            bit 0 = 0: bits 32..63 are the brick's block index s in level 2 (as brick).
//          Fits when 1 + (2L - 1) + (L - 1)(2 + b) + L W <= 128 (L leaves); the encoder
//          takes any separating plane of the groups' boxes (the leaf count is the same).
// The encoding is part of the image: ImageConstants::tableEncoding holds word() (0 for
// direct, so direct images keep their bytes), the cache key says table= for the others.
#pragma once

#include <cstdint>
#include <string>

#include "accel/GridSpace.h"

namespace grug {

enum class TableEncoding : uint8_t { Direct = 0, Brick = 1, BrickKd = 2 };
const char* tableEncodingName(TableEncoding e);

constexpr uint32_t kBrickUniform = 1u << 31;     // level-1 tag: the entry is the record itself
constexpr uint32_t kNoRecordEntry = 0xFFFFFFFFu; // padding of a partial brick's block
constexpr int kMinBrickLog2 = 1;                 // 2 cells per brick edge
constexpr int kMaxBrickLog2 = 6;                 // 64 cells per brick edge (a 1 MiB block)
constexpr uint32_t kTableEntryBytes = 4;         // every entry of level 2, direct's, brick's level 1
constexpr uint32_t kBrickKdEntryBytes = 16;      // brick_kd's level-1 entry

struct TableLayout {
    TableEncoding encoding = TableEncoding::Direct;
    int brickLog2 = 0;              // brick: b, B = 2^b cells per brick edge
    uint32_t bricks[3] = {1, 1, 1}; // brick: b_a = ceil(n_a / B)
    int recordBits = 0;             // brick_kd: W, bits of a record index in an inline tree

    // recordCount: the forest's records (brick_kd's W is the bits of the largest index).
    static TableLayout of(const GridSpace& g, TableEncoding e, int brickLog2, uint64_t recordCount = 1);
    // From ImageConstants::tableEncoding (0: direct).
    static TableLayout fromWord(uint32_t word, const GridSpace& g);
    uint32_t word() const
    {
        return encoding == TableEncoding::Direct
                   ? 0u
                   : uint32_t(encoding) | uint32_t(brickLog2) << 8 | uint32_t(recordBits) << 16;
    }
    bool bricked() const { return encoding != TableEncoding::Direct; }
    uint32_t level1Bytes() const { return encoding == TableEncoding::BrickKd ? kBrickKdEntryBytes : kTableEntryBytes; }

    uint32_t brickEdge() const { return 1u << brickLog2; }
    uint64_t brickCount() const { return uint64_t(bricks[0]) * bricks[1] * bricks[2]; }
    uint32_t cellsPerBrick() const { return 1u << (3 * brickLog2); }
    // Level-1 index of the brick holding a cell.
    uint64_t brickIndex(uint32_t cx, uint32_t cy, uint32_t cz) const
    {
        const int b = brickLog2;
        return (uint64_t(cx >> b) * bricks[1] + (cy >> b)) * bricks[2] + (cz >> b);
    }
    // Index of a cell within its brick's block: the low b bits of each axis, concatenated.
    uint32_t cellInBrick(uint32_t cx, uint32_t cy, uint32_t cz) const
    {
        const int b = brickLog2;
        const uint32_t m = (1u << b) - 1;
        return (cx & m) << (2 * b) | (cy & m) << b | (cz & m);
    }
    // Level-2 entry index of a cell in block s.
    uint64_t blockEntry(uint32_t s, uint32_t cx, uint32_t cy, uint32_t cz) const
    {
        return uint64_t(s) << (3 * brickLog2) | cellInBrick(cx, cy, cz);
    }
    std::string name() const; // "direct", "brick8", "brick_kd4"
};

// brick_kd: one group's cells within a brick, inclusive, in the brick's local cells.
struct BrickBox {
    uint32_t lo[3], hi[3];
    uint32_t record;
};
// Writes the inline entry of a brick whose cells (inside the grid) the boxes tile;
// false when its tree does not fit in 16 bytes (or a record needs more than W bits).
bool encodeBrickTree(const BrickBox* boxes, size_t n, int brickLog2, int recordBits, uint8_t out[16]);
// The record an inline entry names for the cell with local (low b bits) coordinates.
uint32_t decodeBrickTree(const uint8_t entry[16], int brickLog2, int recordBits, const uint32_t local[3]);

} // namespace grug
