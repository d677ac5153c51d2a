// A memory image: the byte-exact content of simulated memory, split into regions
// with base addresses (the address map), plus the constants a kernel keeps in
// registers (scene box, grid parameters), plus a JSON manifest describing how it
// was built.
//
// File format (little-endian), version kImageFormatVersion:
//   char[8]  magic "GRUGIMG\0"
//   u32      version
//   u32      region count R
//   u64      size of the constants block C
//   C bytes  ImageConstants
//   R x 48   region table: u32 id, u32 encoding (0 raw), u64 base, u64 size,
//            u64 element bytes, u64 file offset, u64 stored bytes
//   ...      region payloads
//   u64      manifest length M, then M bytes of manifest JSON
//   u64      FNV-1a 64 checksum of every preceding byte
// Files are written to a temporary name and renamed, so a reader never sees half a file.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "build/GridSpace.h"
#include "geometry/Aabb.h"
#include "geometry/Error.h"
#include "image/Layout.h"

namespace grug {

constexpr uint32_t kImageFormatVersion = 2;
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
    uint32_t pad0 = 0; // explicit: padding bytes would make images nondeterministic
    int64_t gridOriginUnits[3] = {0, 0, 0};
    uint32_t grugRecords = 0;
    uint32_t reserved = 0;

    GridSpace grid() const
    {
        GridSpace g;
        g.log2Cells = gridLog2;
        g.bits = gridBits;
        for (int a = 0; a < 3; ++a) {
            g.exp[a] = gridExp[a];
            g.originUnits[a] = gridOriginUnits[a];
        }
        return g;
    }

    Aabb sceneBox() const
    {
        return {{sceneLo[0], sceneLo[1], sceneLo[2]}, {sceneHi[0], sceneHi[1], sceneHi[2]}};
    }
};

// Stored raw, so it must have no implicit padding.
static_assert(sizeof(ImageConstants) == 6 * 4 + 3 * 4 + 2 * 4 + 3 * 4 + 2 * 4 + 3 * 8 + 2 * 4,
              "ImageConstants has implicit padding");

class MemoryImage {
public:
    struct RegionData {
        uint64_t base = 0;
        uint32_t elementBytes = 1;
        std::vector<uint8_t> bytes;
    };

    // Sets a region's contents; layout() must be called before addresses are used.
    void setRegion(Region r, std::vector<uint8_t> bytes, uint32_t elementBytes);
    // Assigns base addresses: regions in enum order, each aligned to kRegionAlign.
    void layout();

    uint64_t base(Region r) const { return m_regions[int(r)].base; }
    uint64_t size(Region r) const { return m_regions[int(r)].bytes.size(); }
    uint64_t elements(Region r) const { return size(r) / m_regions[int(r)].elementBytes; }
    uint32_t elementBytes(Region r) const { return m_regions[int(r)].elementBytes; }
    uint64_t totalBytes() const;

    // The bytes at [addr, addr + n) of region r. A request outside the region is a
    // model bug (a kernel decoded garbage), reported loudly.
    const uint8_t* at(Region r, uint64_t addr, uint32_t n) const
    {
        const RegionData& d = m_regions[int(r)];
        GRUG_CHECK(addr >= d.base && addr + n <= d.base + d.bytes.size(),
                   "read of " << n << " bytes at 0x" << std::hex << addr << " outside region "
                              << regionName(r));
        return d.bytes.data() + (addr - d.base);
    }

    // The bytes at an address in whichever region holds it (for memory models that
    // serve addresses, not regions). Reading outside every region is a model bug.
    const uint8_t* atAddress(uint64_t addr, uint32_t n) const
    {
        for (const RegionData& d : m_regions)
            if (addr >= d.base && addr + n <= d.base + d.bytes.size()) return d.bytes.data() + (addr - d.base);
        GRUG_CHECK(false, "read of " << n << " bytes at 0x" << std::hex << addr << " outside every region");
        return nullptr;
    }

    ImageConstants constants;
    nlohmann::json manifest = nlohmann::json::object();

    uint64_t checksum() const;    // over the serialised file body (manifest included)
    uint64_t contentHash() const; // over constants and region bytes: what simulated memory holds
    void save(const std::string& path) const;
    static MemoryImage load(const std::string& path); // InputError on any defect
    // The manifest plus the address map and the checksum, as written next to the image.
    nlohmann::json describe() const;

private:
    std::string serialise() const;
    std::array<RegionData, kRegionCount> m_regions;
};

} // namespace grug
