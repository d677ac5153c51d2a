// The GrUG build: a kd-tree whose splits are forced onto grid-cell boundaries
// (decided in the grid's integer space, GridSpace.h) down to threshold nodes; the
// aligned top is then dropped, leaving a forest of free SAH subtrees, one per
// threshold node ("group"), a record per group with its six bounds in cell units,
// and a hash table with one 4-byte entry per cell naming the cell's group (nx * ny * nz
// entries: 2^3k for the pow2 fit, fewer for the bounds fit, GridSpace.h), or the same
// map in a compact encoding (build.grug.table, TableEncoding.h).
//
// Threshold criterion (the paper leaves it open; it is a design-space axis):
//   sah    (default) a node becomes a threshold when no aligned split has a lower SAH
//          cost than the node as a leaf (K_I * N), or when it holds at most
//          `thresholdValue` triangles;
//   prims  aligned splitting (at the SAH-best aligned plane) continues until a node
//          holds at most `thresholdValue` triangles;
//   cells  ... until a node covers at most `thresholdValue` cells;
//   depth  ... until the aligned depth reaches `thresholdValue`.
// Under every criterion a single cell or an empty node is a threshold.
//
// Margin: every group's triangle list holds the triangles that touch its box grown
// by `marginUnits` integer units on each side, and the subtree is built over that
// grown box. The hash and the forced splits agree exactly; the margin absorbs what the
// fixed-point DDA cannot be exact about (origin rounding to 1 unit, N-bit direction
// quantisation), so a DDA that steps around a corner differently from the real ray
// cannot lose a hit. 0 selects the default, kDefaultMarginUnits.
//
// Phases: (1) the aligned top, serially, in depth-first order (below child first), which
// fixes the groups and their record order; (2) the groups' subtrees, on `threads` threads
// (largest first), spliced into one node array in record order; (3) the hash table, in
// slabs of x on every thread (the brick encoding: slabs one brick thick, each encoded
// from its own slab of direct entries, so the full per-cell table is never held). The
// output is bit-identical at any thread count and to the serial builder this replaced
// (tests/unit/image_threads.cpp).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "accel/GridSpace.h"
#include "accel/KdBuilder.h"
#include "accel/TableEncoding.h"
#include "geometry/DefaultInit.h"
#include "geometry/Scene.h"

namespace grug {

enum class Threshold : uint8_t { Sah, Prims, Cells, Depth };
const char* thresholdName(Threshold t);

struct GrugBuildParams {
    int log2Cells = 6;               // 64^3 for quick runs; the paper uses 9 (512^3)
    int fixedBits = 24;              // N
    GridFit gridFit = GridFit::Pow2; // pow2: 2^k cells per axis; bounds: n_a cells fitted to the scene
    Threshold threshold = Threshold::Sah;
    uint32_t thresholdValue = 8;
    uint32_t marginUnits = 0;                    // 0: default
    KdBuildParams subtree;                       // the free splits below threshold nodes
    uint64_t maxTableBytes = uint64_t(2) << 30;  // refuse bigger tables (every table region together)
    TableEncoding table = TableEncoding::Direct; // how the table maps cells to records (TableEncoding.h)
    int tableBrickLog2 = 3;                      // brick: 2^b cells per brick edge
    int threads = 0; // build threads; 0: hardware concurrency. The output does not depend on it

    uint32_t effectiveMargin() const;
};

constexpr uint32_t kNoSubtree = 0xFFFFFFFFu;
// 1 unit of origin rounding + about 2 of direction quantisation over a full grid
// diagonal (the DDA direction has as many bits as the positions), doubled.
constexpr uint32_t kDefaultMarginUnits = 8;

// A group record as stored in memory (16 bytes): inclusive cell bounds and the
// index of the subtree root in the GrUG node region (kNoSubtree: an empty group).
struct GroupRecord {
    uint16_t lo[3];
    uint16_t hi[3];
    uint32_t root;
};
static_assert(sizeof(GroupRecord) == 16, "group record must be 16 bytes");
constexpr uint32_t kGroupRecordBytes = 16;
constexpr uint32_t kHashEntryBytes = 4;

struct GrugBuildStats {
    uint64_t groups = 0, emptyGroups = 0, alignedNodes = 0;
    int maxAlignedDepth = 0;
    uint64_t subtreeNodes = 0, subtreeLeafRefs = 0, groupTriangleRefs = 0;
    int maxSubtreeDepth = 0;
    double meanCellsPerGroup = 0, meanTrianglesPerGroup = 0;
};

struct GrugForest {
    GridSpace grid;
    uint32_t marginUnits = 0;
    std::vector<KdNode> nodes;         // all subtrees, each self-contained
    std::vector<uint32_t> leafIndices; // their leaf lists
    std::vector<GroupRecord> records;
    TableLayout tableLayout; // the encoding of the table below
    // direct: cellCount() entries, record index per cell (not zero-filled first: every
    // entry is written); empty for the other encodings
    std::vector<uint32_t, DefaultInitAllocator<uint32_t>> table;
    // brick: level 1 (one entry per brick) and level 2 (a block per non-uniform brick)
    std::vector<uint32_t> tableBricks, tableCells;
    uint64_t uniformBricks = 0;
    GrugBuildStats stats;
};

GrugForest buildGrug(const Scene& scene, const GrugBuildParams& p);

} // namespace grug
