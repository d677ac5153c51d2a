// A memory image: the byte-exact content of simulated memory, split into regions
// with base addresses (the address map), plus the constants a kernel keeps in
// registers (scene box, grid parameters), plus a JSON manifest describing how it
// was built.
//
// File format (little-endian), version kImageFormatVersion (4):
//   char[8]  magic "GRUGIMG\0"
//   u32      version
//   u32      region count R
//   u64      size of the constants block C
//   C bytes  ImageConstants
//   R x 48   region table: u32 id, u32 encoding (0 raw), u64 base, u64 size,
//            u64 element bytes, u64 file offset, u64 stored bytes
//   u64      content hash (contentHash(): FNV-1a 64 over constants and region bytes)
//   u64      manifest offset, u64 manifest length
//   u64      file size (every byte, the trailer included)
//   ...      zero padding; each region payload starts at a file offset that is a
//            multiple of kRegionAlign (4096), so a mapped payload is page-aligned
//   M bytes  manifest JSON
//   u64      LaneHash64 (geometry/Hash.h) of every preceding byte
// load() checks the header against the file's size before it maps the file (a short
// file is an InputError, never a SIGBUS), maps it read-only, and checks the trailer at
// memory speed; region bytes are then served from the mapping, not copied. The content
// hash is computed once, when the image is built, and read back from the header.
// Files are written to a temporary name and renamed, so a reader never sees half a file.
//
// Versions: kImageFormatVersion is the file's container format (this layout);
// kImageLayoutVersion is the layout of simulated memory (Layout.h and the builders),
// written into ImageBuildParams::canonical() ("format=", the manifest's build_params).
// Both are part of every cache key, so grugsims of different versions keep separate
// files in one cache folder. load() refuses a file of another container version, so
// such a file found under a key (copied by hand, say) is rebuilt, never misread.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

#include "accel/GridSpace.h"
#include "accel/TableEncoding.h"
#include "geometry/Aabb.h"
#include "geometry/Error.h"
#include "image/Layout.h"

namespace grug {

// The file container (v2: no content hash, copied on load; v3: 7 regions, before the
// table encodings' table_bricks and table_cells).
constexpr uint32_t kImageFormatVersion = 4;
constexpr uint32_t kImageLayoutVersion = 2; // the bytes of simulated memory (cache keys say "format=")
constexpr uint64_t kRegionAlign = 4096;
constexpr uint64_t kFirstBase = 0x10000; // address 0 is never valid

// Constants a kernel holds in registers for a whole frame (not counted as reads).
struct ImageConstants {
    float sceneLo[3] = {0, 0, 0};
    float sceneHi[3] = {0, 0, 0};
    uint32_t kdRoot = 0;
    uint32_t hasKd = 0;
    uint32_t hasGrug = 0;
    // GrUG grid (GridSpace) and forest, valid when hasGrug.
    int32_t gridLog2 = 0;
    int32_t gridBits = 0;
    int32_t gridExp[3] = {0, 0, 0};
    uint32_t marginUnits = 0;
    // The grid's fit and cells per axis (GridSpace::cells): 0 for the pow2 fit (2^k
    // cells per axis; this word was padding before the bounds fit, so pow2 images keep
    // their bytes); for the bounds fit bit 31 set and n_a - 1 in bits 10a..10a+9.
    uint32_t gridCells = 0;
    int64_t gridOriginUnits[3] = {0, 0, 0};
    uint32_t grugRecords = 0;
    // The hash table's encoding, TableLayout::word() (build/TableEncoding.h): 0 for
    // direct (this word was padding before the encodings, so direct images keep their bytes).
    uint32_t tableEncoding = 0;

    GridSpace grid() const
    {
        GridSpace g;
        g.log2Cells = gridLog2;
        g.bits = gridBits;
        g.fitMode = gridCells ? GridFit::Bounds : GridFit::Pow2;
        for (int a = 0; a < 3; ++a) {
            g.exp[a] = gridExp[a];
            g.originUnits[a] = gridOriginUnits[a];
            g.cells[a] = gridCells ? ((gridCells >> (10 * a)) & 1023u) + 1 : g.maxCellsPerAxis();
        }
        return g;
    }
    void setGrid(const GridSpace& g)
    {
        gridLog2 = g.log2Cells;
        gridBits = g.bits;
        gridCells = 0;
        for (int a = 0; a < 3; ++a) {
            gridExp[a] = g.exp[a];
            gridOriginUnits[a] = g.originUnits[a];
            if (g.fitMode == GridFit::Bounds) gridCells |= (g.cells[a] - 1) << (10 * a);
        }
        if (g.fitMode == GridFit::Bounds) gridCells |= 1u << 31;
    }

    TableLayout tableLayout() const { return TableLayout::fromWord(tableEncoding, grid()); }

    Aabb sceneBox() const { return {{sceneLo[0], sceneLo[1], sceneLo[2]}, {sceneHi[0], sceneHi[1], sceneHi[2]}}; }
};

// Stored raw, so it must have no implicit padding.
static_assert(sizeof(ImageConstants) == 6 * 4 + 3 * 4 + 2 * 4 + 3 * 4 + 2 * 4 + 3 * 8 + 2 * 4,
              "ImageConstants has implicit padding");

// What a file's header says, read without mapping or checking the payloads (for
// `grugsim cache list`). Fields past `version` are valid only when version is current.
struct ImageFileInfo {
    uint32_t version = 0;
    uint64_t fileBytes = 0;
    uint64_t contentHash = 0;
    ImageConstants constants;
    nlohmann::json manifest = nlohmann::json::object();
};

class MemoryImage {
public:
    // Sets a region's contents; the vector is kept (moved in), not copied.
    // layout() must be called before addresses are used.
    template <typename T, typename A> void setRegion(Region r, std::vector<T, A> v, uint32_t elementBytes)
    {
        static_assert(std::is_trivially_copyable<T>::value, "region elements are stored raw");
        auto keep = std::make_shared<const std::vector<T, A>>(std::move(v));
        adopt(r, reinterpret_cast<const uint8_t*>(keep->data()), uint64_t(keep->size()) * sizeof(T), elementBytes,
              keep);
    }
    // Assigns base addresses: regions in enum order, each aligned to kRegionAlign.
    void layout();

    uint64_t base(Region r) const { return m_regions[int(r)].base; }
    uint64_t size(Region r) const { return m_regions[int(r)].size; }
    uint64_t elements(Region r) const { return size(r) / m_regions[int(r)].elementBytes; }
    uint32_t elementBytes(Region r) const { return m_regions[int(r)].elementBytes; }
    uint64_t totalBytes() const;
    // Bytes of the GrUG hash table, every region of its encoding (isTableRegion).
    uint64_t tableBytes() const;
    // The record index the table holds for a cell, decoded on the host, and the table
    // reads a lookup of it takes (1, or 2 for a non-uniform brick). For tests and
    // reports only: kernels read the table through their memory port.
    uint32_t tableRecord(const uint32_t cell[3], int* reads = nullptr) const;

    // The bytes at [addr, addr + n) of region r. A request outside the region is a
    // model bug (a kernel decoded garbage), reported loudly.
    const uint8_t* at(Region r, uint64_t addr, uint32_t n) const
    {
        const RegionData& d = m_regions[int(r)];
        GRUG_CHECK(addr >= d.base && addr + n <= d.base + d.size,
                   "read of " << n << " bytes at 0x" << std::hex << addr << " outside region " << regionName(r));
        return d.data + (addr - d.base);
    }

    // The bytes at an address in whichever region holds it (for memory models that
    // serve addresses, not regions). Reading outside every region is a model bug.
    const uint8_t* atAddress(uint64_t addr, uint32_t n) const
    {
        for (const RegionData& d : m_regions)
            if (addr >= d.base && addr + n <= d.base + d.size) return d.data + (addr - d.base);
        GRUG_CHECK(false, "read of " << n << " bytes at 0x" << std::hex << addr << " outside every region");
        return nullptr;
    }

    ImageConstants constants;
    nlohmann::json manifest = nlohmann::json::object();

    uint64_t checksum() const; // the file trailer save() writes (LaneHash64 of the file body)
    // FNV-1a 64 over constants and region bytes: what simulated memory holds. Computed
    // once (under 1 ns a byte) and remembered until a region or the constants change; a
    // loaded image reads it from the header. The first call on a built image is not
    // thread-safe (call it before sharing the image between threads, as save() does).
    uint64_t contentHash() const;
    void save(const std::string& path) const;
    // InputError (naming the file) on any defect. threads: for the checksum (0: all cores).
    static MemoryImage load(const std::string& path, int threads = 0);
    // The header and manifest of an image file, without mapping or checking it.
    static ImageFileInfo peek(const std::string& path);
    // The manifest plus the address map and the content hash, as written next to the image.
    nlohmann::json describe() const;
    // True when the region bytes are served from a mapped file (a loaded image).
    bool mapped() const { return m_mapped; }

private:
    struct RegionData {
        uint64_t base = 0;
        uint32_t elementBytes = 1;
        const uint8_t* data = nullptr;
        uint64_t size = 0;
        std::shared_ptr<const void> keep; // owns the bytes: a vector, or the file mapping
    };
    void adopt(Region r, const uint8_t* data, uint64_t size, uint32_t elementBytes, std::shared_ptr<const void> keep);
    template <typename Sink> void emitFile(Sink&& sink) const;
    uint64_t computeContentHash() const;

    std::array<RegionData, kRegionCount> m_regions;
    bool m_mapped = false;
    // contentHash() cache, valid while the regions, bases and constants are unchanged.
    mutable bool m_hashKnown = false;
    mutable uint64_t m_hash = 0;
    mutable ImageConstants m_hashConstants;
};

} // namespace grug
