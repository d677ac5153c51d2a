// The compact hash-table encodings (build.grug.table, build/TableEncoding.h): the
// brick table decodes, for every cell of the grid, to the record the direct table
// holds; a uniform brick is one entry (one read), only non-uniform bricks have a
// second-level block; the kernel reads exactly that (one table read in a uniform
// brick, a dependent second one otherwise) and its hits and every non-table read are
// the direct table's. Pow2 and bounds grids (partial bricks at the max faces).
#include <cstring>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "Config.h"
#include "FunctionalRun.h"
#include "Params.h"
#include "RayGenerators.h"
#include "geometry/Error.h"
#include "image/ImageBuilder.h"
#include "procedural/Procedural.h"
#include "rays/RayGen.h"

using namespace grug;

namespace {

ImageBuildParams params(int k, GridFit fit, TableEncoding e, int brickLog2, int threads = 0)
{
    ImageBuildParams p;
    p.buildKd = false;
    p.grug.log2Cells = k;
    p.grug.gridFit = fit;
    p.grug.table = e;
    p.grug.tableBrickLog2 = brickLog2;
    p.threads = threads;
    return p;
}

struct Case {
    const char* scene;
    int k;
    GridFit fit;
    int brickLog2;
};

const Case kCases[] = {
    {"proc:room:3000:4", 5, GridFit::Pow2, 2},      {"proc:room:3000:4", 5, GridFit::Bounds, 2},
    {"proc:terrain:4000:5", 6, GridFit::Bounds, 3}, {"proc:terrain:4000:5", 6, GridFit::Pow2, 1},
    {"proc:forest:3000:9", 5, GridFit::Bounds, 4},  {"proc:forest:3000:9", 3, GridFit::Bounds, 6},
};

std::string name(const Case& c, TableEncoding e)
{
    return std::string(c.scene) + " 2^" + std::to_string(c.k) + " " + gridFitName(c.fit) + " " + tableEncodingName(e) +
           std::to_string(1 << c.brickLog2);
}

const TableEncoding kCompact[] = {TableEncoding::Brick, TableEncoding::BrickKd};

// Whether a level-1 entry ends the lookup (brick: the uniform tag; brick_kd: inline).
bool oneRead(TableEncoding e, const uint8_t* entry)
{
    return e == TableEncoding::Brick ? (loadU32(entry) & kBrickUniform) != 0 : (entry[0] & 1u) != 0;
}

} // namespace

TEST(TableEncoding, BrickDecodesToTheDirectEntryOfEveryCell)
{
    uint64_t kdBlocks = 0; // brick_kd bricks whose tree did not fit: the fallback is exercised
    for (const Case& c : kCases)
        for (const TableEncoding enc : kCompact) {
            const Scene s = makeProcedural(c.scene);
            const MemoryImage direct = buildImage(s, params(c.k, c.fit, TableEncoding::Direct, 0));
            const MemoryImage brick = buildImage(s, params(c.k, c.fit, enc, c.brickLog2));
            const uint32_t L1 = enc == TableEncoding::Brick ? 4u : 16u;
            const GridSpace g = direct.constants.grid();
            const TableLayout t = brick.constants.tableLayout();
            ASSERT_EQ(t.encoding, enc) << name(c, enc);
            ASSERT_EQ(t.brickLog2, c.brickLog2);
            EXPECT_EQ(direct.constants.tableEncoding, 0u) << "a direct image keeps the word that was padding";
            EXPECT_EQ(brick.size(Region::HashTable), 0u);
            EXPECT_EQ(direct.size(Region::TableBricks) + direct.size(Region::TableCells), 0u);
            // Everything but the table is the direct image's.
            for (Region r : {Region::GrugNodes, Region::GrugLeafLists, Region::GrugRecords, Region::Triangles}) {
                ASSERT_EQ(brick.size(r), direct.size(r)) << name(c, enc) << " " << regionName(r);
                if (direct.size(r)) {
                    EXPECT_EQ(
                        0, std::memcmp(brick.at(r, brick.base(r), 1), direct.at(r, direct.base(r), 1), direct.size(r)))
                        << name(c, enc) << " " << regionName(r);
                }
            }
            const uint32_t B = 1u << c.brickLog2;
            for (int a = 0; a < 3; ++a) EXPECT_EQ(t.bricks[a], (g.cells[a] + B - 1) / B) << "partial bricks count";
            ASSERT_EQ(brick.elements(Region::TableBricks), t.brickCount()) << name(c, enc);
            // Per brick: the distinct records of its cells inside the grid.
            std::vector<std::set<uint32_t>> recordsOfBrick(t.brickCount());
            uint64_t oneReadCells = 0, twoReads = 0;
            for (uint32_t x = 0; x < g.cells[0]; ++x)
                for (uint32_t y = 0; y < g.cells[1]; ++y)
                    for (uint32_t z = 0; z < g.cells[2]; ++z) {
                        const uint32_t cell[3] = {x, y, z};
                        int rd = 0, rb = 0;
                        const uint32_t want = direct.tableRecord(cell, &rd);
                        ASSERT_EQ(rd, 1) << "direct: one read";
                        const uint32_t got = brick.tableRecord(cell, &rb);
                        ASSERT_EQ(got, want) << name(c, enc) << " cell " << x << "," << y << "," << z;
                        recordsOfBrick[t.brickIndex(x, y, z)].insert(want);
                        (rb == 1 ? oneReadCells : twoReads) += 1;
                        const uint8_t* entry = brick.at(
                            Region::TableBricks, brick.base(Region::TableBricks) + t.brickIndex(x, y, z) * L1, L1);
                        EXPECT_EQ(rb == 1, oneRead(enc, entry));
                    }
            uint64_t uniform = 0, inlined = 0, blocks = 0;
            for (uint64_t i = 0; i < t.brickCount(); ++i) {
                const uint8_t* entry = brick.at(Region::TableBricks, brick.base(Region::TableBricks) + i * L1, L1);
                ASSERT_FALSE(recordsOfBrick[i].empty()) << "every brick holds a cell of the grid";
                const bool isUniform = recordsOfBrick[i].size() == 1;
                uniform += isUniform;
                if (enc == TableEncoding::Brick) {
                    EXPECT_EQ(isUniform, oneRead(enc, entry))
                        << name(c, enc) << " brick " << i << ": uniform exactly when one group fills it";
                } else {
                    if (isUniform || recordsOfBrick[i].size() <= 3) {
                        EXPECT_TRUE(oneRead(enc, entry))
                            << name(c, enc) << " brick " << i << ": up to 3 groups fit inline";
                    }
                    inlined += oneRead(enc, entry);
                }
                blocks += !oneRead(enc, entry);
            }
            if (enc == TableEncoding::BrickKd && t.brickLog2 <= 3) {
                EXPECT_GT(inlined, uniform) << name(c, enc) << ": some non-uniform bricks are inline";
            }
            // Only bricks that need it have a block, B^3 entries each.
            EXPECT_EQ(brick.elements(Region::TableCells), blocks * t.cellsPerBrick()) << name(c, enc);
            if (enc == TableEncoding::BrickKd) kdBlocks += blocks;
            if (t.brickCount() == 1) {
                EXPECT_EQ(uniform, 0u) << name(c, enc) << ": one partial brick, cut by the groups";
            } else {
                EXPECT_GT(uniform, 0u) << name(c, enc) << ": a scene's empty space is uniform bricks";
            }
            EXPECT_GT(twoReads, 0u) << name(c, enc) << ": some group boundary cuts a brick";
            EXPECT_EQ(oneReadCells + twoReads, g.cellCount());
            EXPECT_EQ(brick.tableBytes(), t.brickCount() * L1 + blocks * t.cellsPerBrick() * 4)
                << name(c, enc) << ": an entry a brick, B^3 x 4 B a block (small grids with big bricks beat no direct)";
            const nlohmann::json d = brick.describe();
            EXPECT_EQ(d["grug_build"]["table"], tableEncodingName(enc));
            EXPECT_EQ(d["grug_build"]["table_blocks"].get<uint64_t>(), blocks);
            EXPECT_DOUBLE_EQ(d["grug_build"]["table_mb"].get<double>(), double(brick.tableBytes()) / double(1 << 20));
            EXPECT_EQ(direct.describe()["grug_build"]["table"], "direct");
        }
    EXPECT_GT(kdBlocks, 0u) << "some brick_kd brick has too many groups to be inline";
}

TEST(TableEncoding, BrickBytesDoNotDependOnThreadsAndTheKeySaysTheEncoding)
{
    const Scene s = makeProcedural("proc:terrain:4000:5");
    const MemoryImage one = buildImage(s, params(6, GridFit::Bounds, TableEncoding::Brick, 2, 1));
    const MemoryImage three = buildImage(s, params(6, GridFit::Bounds, TableEncoding::Brick, 2, 3));
    EXPECT_EQ(one.contentHash(), three.contentHash());
    EXPECT_EQ(one.checksum(), three.checksum());
    const MemoryImage other = buildImage(s, params(6, GridFit::Bounds, TableEncoding::Brick, 3, 2));
    EXPECT_NE(one.contentHash(), other.contentHash());
    const std::string direct = params(6, GridFit::Bounds, TableEncoding::Direct, 2).canonical();
    const std::string brick4 = params(6, GridFit::Bounds, TableEncoding::Brick, 2).canonical();
    const std::string brick8 = params(6, GridFit::Bounds, TableEncoding::Brick, 3).canonical();
    EXPECT_EQ(direct.find("table="), std::string::npos) << "direct keys stay as they were: " << direct;
    EXPECT_NE(brick4, direct);
    EXPECT_NE(brick4, brick8);
    EXPECT_EQ(direct, params(6, GridFit::Bounds, TableEncoding::Direct, 3).canonical())
        << "the brick size is not part of a direct image's key";
}

TEST(TableEncoding, UniformBricksTakeOneReadAndHitsAndOtherReadsAreDirects)
{
    for (const Case& c : kCases)
        for (const TableEncoding enc : kCompact) {
            const Scene s = makeProcedural(c.scene);
            const MemoryImage direct = buildImage(s, params(c.k, c.fit, TableEncoding::Direct, 0));
            const MemoryImage brick = buildImage(s, params(c.k, c.fit, enc, c.brickLog2));
            std::vector<Ray> rays = primaryRays(chooseCamera(s, "", 1.0f), 24, 24);
            const auto extra = test::randomRays(s, 400, 11);
            rays.insert(rays.end(), extra.begin(), extra.end());
            // Step the kernel by hand: after each level-1 read, the next read is the record
            // (a uniform brick) or the brick's block (then the record).
            auto k = makeKernel(Scheme::Grug, brick);
            uint64_t uniformLookups = 0, blockLookups = 0;
            for (const Ray& r : rays) {
                k->start(r, Query::Closest);
                bool afterUniform = false, afterBlock = false;
                while (!k->done()) {
                    const MemRequest rq = k->request();
                    if (afterUniform) {
                        EXPECT_EQ(rq.region, Region::GrugRecords) << name(c, enc) << ": a uniform brick, one read";
                    }
                    if (afterBlock) {
                        EXPECT_EQ(rq.region, Region::TableCells) << name(c, enc) << ": a block, a second read";
                    }
                    afterUniform = afterBlock = false;
                    EXPECT_NE(rq.region, Region::HashTable);
                    const uint8_t* data = brick.at(rq.region, rq.addr, rq.bytes);
                    if (rq.region == Region::TableBricks) {
                        EXPECT_EQ(rq.bytes, enc == TableEncoding::Brick ? 4u : 16u);
                        const bool uniform = oneRead(enc, data);
                        (uniform ? afterUniform : afterBlock) = true;
                        (uniform ? uniformLookups : blockLookups) += 1;
                    }
                    k->supply(data);
                }
            }
            if (brick.constants.tableLayout().brickCount() > 1) {
                EXPECT_GT(uniformLookups, 0u) << name(c, enc);
            }
            if (enc == TableEncoding::Brick) {
                EXPECT_GT(blockLookups, 0u) << name(c, enc);
            } else if (brick.size(Region::TableCells) == 0) {
                EXPECT_EQ(blockLookups, 0u) << name(c, enc) << ": every brick inline";
            }

            std::vector<Hit> hd, hb;
            const SchemeStats d = runFunctional(direct, Scheme::Grug, rays, Query::Closest, &hd);
            const SchemeStats b = runFunctional(brick, Scheme::Grug, rays, Query::Closest, &hb);
            size_t differ = 0;
            for (size_t i = 0; i < rays.size(); ++i) differ += std::memcmp(&hd[i], &hb[i], sizeof(Hit)) != 0;
            EXPECT_EQ(differ, 0u) << name(c, enc) << ": hits bit for bit";
            for (int r = 0; r < kRegionCount; ++r)
                if (!isTableRegion(Region(r))) {
                    EXPECT_EQ(b.reads[size_t(r)], d.reads[size_t(r)]) << name(c, enc) << " " << regionName(Region(r));
                }
            EXPECT_EQ(b.ops.hashLookups, d.ops.hashLookups);
            EXPECT_EQ(d.reads[size_t(Region::HashTable)], d.ops.hashLookups);
            EXPECT_EQ(b.reads[size_t(Region::TableBricks)], b.ops.hashLookups) << "one level-1 read per lookup";
            EXPECT_EQ(b.reads[size_t(Region::TableBricks)], uniformLookups + blockLookups);
            EXPECT_EQ(b.reads[size_t(Region::TableCells)], blockLookups)
                << "a level-2 read per non-uniform brick lookup";
            EXPECT_EQ(b.reads[size_t(Region::HashTable)], 0u);
            EXPECT_EQ(b.traversalReads(), d.traversalReads() + blockLookups);
        }
}

TEST(TableEncoding, LayoutWordRoundTripsAndPartialBricks)
{
    GridSpace g;
    g.log2Cells = 9;
    g.cells[0] = 319;
    g.cells[1] = 317;
    g.cells[2] = 495;
    g.fitMode = GridFit::Bounds;
    const TableLayout t = TableLayout::of(g, TableEncoding::Brick, 3);
    EXPECT_EQ(t.bricks[0], 40u);
    EXPECT_EQ(t.bricks[1], 40u);
    EXPECT_EQ(t.bricks[2], 62u);
    const TableLayout back = TableLayout::fromWord(t.word(), g);
    EXPECT_EQ(back.encoding, TableEncoding::Brick);
    EXPECT_EQ(back.brickLog2, 3);
    EXPECT_EQ(back.brickCount(), t.brickCount());
    EXPECT_EQ(t.name(), "brick8");
    EXPECT_EQ(TableLayout::fromWord(0, g).encoding, TableEncoding::Direct);
    EXPECT_EQ(TableLayout().word(), 0u);
    // The last cell: its brick is the last, its entry in the block is the low bits.
    EXPECT_EQ(t.brickIndex(318, 316, 494), t.brickCount() - 1);
    EXPECT_EQ(t.cellInBrick(318, 316, 494), (6u << 6) | (4u << 3) | 6u);
    EXPECT_EQ(t.blockEntry(5, 318, 316, 494), 5u * 512 + ((6u << 6) | (4u << 3) | 6u));
    EXPECT_THROW(TableLayout::of(g, TableEncoding::Brick, 0), InputError);
    EXPECT_THROW(TableLayout::of(g, TableEncoding::Brick, 7), InputError);
}

namespace {

std::string configError(const std::vector<std::string>& sets)
{
    try {
        Config c;
        for (const std::string& s : sets) c.setAssignment(s);
        Params::fromConfig(c);
        c.checkAllRead();
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

} // namespace

TEST(TableEncoding, KeysAreCheckedAndReachTheBuild)
{
    const std::string bad = configError({"build.grug.table=bricks"});
    EXPECT_NE(bad.find("build.grug.table"), std::string::npos) << bad;
    EXPECT_NE(bad.find("bricks"), std::string::npos) << bad;
    for (const char* v : {"3", "1", "128", "0"}) {
        const std::string e = configError({std::string("build.grug.table_brick=") + v});
        EXPECT_NE(e.find("build.grug.table_brick"), std::string::npos) << v << ": " << e;
        EXPECT_NE(e.find(std::string("(got ") + v + ")"), std::string::npos) << e;
    }
    Config c;
    c.setAssignment("build.grug.table=brick");
    c.setAssignment("build.grug.table_brick=16");
    const Params p = Params::fromConfig(c);
    const GrugBuildParams b = p.grugBuild.buildParams(p.kd);
    EXPECT_EQ(b.table, TableEncoding::Brick);
    EXPECT_EQ(b.tableBrickLog2, 4);
    Config d;
    const Params q = Params::fromConfig(d);
    EXPECT_EQ(q.grugBuild.buildParams(q.kd).table, TableEncoding::Direct) << "direct is the default";
}
