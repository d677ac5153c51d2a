// Byte layout of everything the simulated cores read from memory. The writer
// (MemoryImage) and the decoders (the traversal step machines in modules/) both
// use these definitions, so the bytes are the single source of truth.
//
// All words are little-endian.
//
// kd node, 8 bytes (in the manner of pbrt's KdAccelNode):
//   word0 bits [1:0]  axis 0/1/2 for an interior node, 3 for a leaf
//   interior: word0 bits [31:2] = index of the "above" child (the "below" child is
//             the next node), word1 = split position as IEEE float bits
//   leaf:     word0 bits [31:2] = number of triangles n; word1 = the triangle index
//             itself when n == 1, else the element offset of n uint32 triangle
//             indices in the leaf-list region
// triangle, 36 bytes: v0.xyz, v1.xyz, v2.xyz as floats, at index * 36 in the
//   triangle region (global triangle order)
#pragma once

#include <cstdint>
#include <cstring>
#include <string>

namespace grug {

enum class Region : uint8_t {
    KdNodes = 0,
    KdLeafLists,
    Triangles,
    GrugNodes,
    GrugLeafLists,
    GrugRecords,
    HashTable,   // build.grug.table = "direct": one entry per cell
    TableBricks, // "brick": one entry per brick (build/TableEncoding.h)
    TableCells,  // "brick": a block of per-cell entries per non-uniform brick
    Count
};
// The first region added after image layout 2: the content hash of an image leaves out
// regions from here on while they are empty, so images without them keep their hash.
constexpr Region kFirstLaterRegion = Region::TableBricks;
constexpr int kRegionCount = int(Region::Count);

const char* regionName(Region r);
// Parses a name written by regionName; returns false when unknown.
bool regionFromName(const std::string& name, Region& out);

// Regions whose reads the paper counts as traversal reads (everything but triangles).
inline bool isTraversalRegion(Region r)
{
    return r != Region::Triangles;
}
// Regions of the GrUG hash table, whatever its encoding: served by the table memory.
inline bool isTableRegion(Region r)
{
    return r == Region::HashTable || r == Region::TableBricks || r == Region::TableCells;
}

constexpr uint32_t kKdNodeBytes = 8;
constexpr uint32_t kTriangleBytes = 36;
constexpr uint32_t kLeafIndexBytes = 4;
constexpr uint32_t kLeafFlag = 3;
constexpr uint32_t kMaxNodeIndex = (1u << 30) - 1;

struct KdNode {
    uint32_t word0 = 0;
    uint32_t word1 = 0;

    static KdNode interior(int axis, float split, uint32_t aboveChild)
    {
        KdNode n;
        n.word0 = (aboveChild << 2) | uint32_t(axis);
        std::memcpy(&n.word1, &split, 4);
        return n;
    }
    static KdNode leaf(uint32_t nPrims, uint32_t primOrOffset)
    {
        KdNode n;
        n.word0 = (nPrims << 2) | kLeafFlag;
        n.word1 = primOrOffset;
        return n;
    }
    bool isLeaf() const { return (word0 & 3u) == kLeafFlag; }
    int axis() const { return int(word0 & 3u); }
    uint32_t aboveChild() const { return word0 >> 2; }
    uint32_t primCount() const { return word0 >> 2; }
    uint32_t primOrOffset() const { return word1; }
    float split() const
    {
        float f;
        std::memcpy(&f, &word1, 4);
        return f;
    }
};
static_assert(sizeof(KdNode) == 8, "kd node must be 8 bytes");

inline uint32_t loadU32(const uint8_t* p)
{
    uint32_t v;
    std::memcpy(&v, p, 4);
    return v;
}
inline float loadF32(const uint8_t* p)
{
    float v;
    std::memcpy(&v, p, 4);
    return v;
}

} // namespace grug
