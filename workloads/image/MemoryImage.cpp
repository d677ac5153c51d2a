#include "image/MemoryImage.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <type_traits>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "geometry/Hash.h"

namespace grug {

static_assert(std::is_trivially_copyable<ImageConstants>::value, "constants are stored raw");

namespace {
constexpr char kMagic[8] = {'G', 'R', 'U', 'G', 'I', 'M', 'G', '\0'};
constexpr uint64_t kEntryBytes = 48;
// magic, version, count, constants size, constants, region table, content hash,
// manifest offset and length, file size.
constexpr uint64_t kHeaderBytes = 8 + 4 + 4 + 8 + sizeof(ImageConstants) + uint64_t(kRegionCount) * kEntryBytes + 4 * 8;
static_assert(kHeaderBytes <= kRegionAlign, "the header fits in the first page");
const uint8_t kZeros[kRegionAlign] = {};

uint64_t alignUp(uint64_t v)
{
    return (v + kRegionAlign - 1) / kRegionAlign * kRegionAlign;
}

template <typename T> void put(std::string& s, const T& v)
{
    s.append(reinterpret_cast<const char*>(&v), sizeof(T));
}

struct Entry {
    uint32_t id, encoding;
    uint64_t base, size, elementBytes, offset, stored;
};

struct Header {
    uint32_t version = 0;
    ImageConstants constants;
    Entry entries[kRegionCount];
    uint64_t contentHash = 0, manifestOffset = 0, manifestBytes = 0, fileBytes = 0;
};

// Reads the header from the first bytes of a file of `fileBytes` bytes and checks that
// everything it points at lies inside the file, so mapping it cannot fault.
Header parseHeader(const uint8_t* p, uint64_t n, uint64_t fileBytes, const std::string& path)
{
    Header h;
    uint64_t pos = 0;
    auto get = [&](void* out, uint64_t bytes, const char* what) {
        if (pos + bytes > n) throw InputError(path + ": memory image is truncated (reading " + what + ")");
        std::memcpy(out, p + pos, bytes);
        pos += bytes;
    };
    char magic[8];
    if (n < 8) throw InputError(path + ": not a grugsim memory image (bad magic)");
    get(magic, 8, "magic");
    if (std::memcmp(magic, kMagic, 8) != 0) throw InputError(path + ": not a grugsim memory image (bad magic)");
    get(&h.version, 4, "version");
    if (h.version != kImageFormatVersion)
        throw InputError(path + ": memory image version " + std::to_string(h.version) +
                         ", this grugsim reads version " + std::to_string(kImageFormatVersion));
    uint32_t count = 0;
    uint64_t csize = 0;
    get(&count, 4, "region count");
    if (count != uint32_t(kRegionCount)) throw InputError(path + ": unexpected region count");
    get(&csize, 8, "constants size");
    if (csize != sizeof(ImageConstants)) throw InputError(path + ": unexpected constants size");
    get(&h.constants, sizeof(ImageConstants), "constants");
    for (auto& e : h.entries) {
        get(&e.id, 4, "region id");
        get(&e.encoding, 4, "region encoding");
        get(&e.base, 8, "region base");
        get(&e.size, 8, "region size");
        get(&e.elementBytes, 8, "element size");
        get(&e.offset, 8, "region offset");
        get(&e.stored, 8, "region stored size");
    }
    get(&h.contentHash, 8, "content hash");
    get(&h.manifestOffset, 8, "manifest offset");
    get(&h.manifestBytes, 8, "manifest length");
    get(&h.fileBytes, 8, "file size");
    if (h.fileBytes != fileBytes)
        throw InputError(path + ": memory image is truncated or damaged: its header says " +
                         std::to_string(h.fileBytes) + " bytes, the file has " + std::to_string(fileBytes));
    const uint64_t body = fileBytes - 8; // before the trailer
    auto inside = [&](uint64_t off, uint64_t len) { return off >= kHeaderBytes && off <= body && len <= body - off; };
    for (uint32_t i = 0; i < count; ++i) {
        const Entry& e = h.entries[i];
        if (e.id != i || e.encoding != 0 || e.stored != e.size || e.elementBytes == 0 || e.elementBytes > 1u << 20 ||
            e.offset % kRegionAlign != 0 || !inside(e.offset, e.size))
            throw InputError(path + ": bad region table entry " + std::to_string(i));
    }
    if (!inside(h.manifestOffset, h.manifestBytes)) throw InputError(path + ": bad manifest location");
    return h;
}

// A read-only mapping of a whole file; unmapped when the last region lets go.
struct Mapping {
    void* addr = MAP_FAILED;
    size_t bytes = 0;
    Mapping() = default;
    Mapping(const Mapping&) = delete;
    Mapping& operator=(const Mapping&) = delete;
    ~Mapping()
    {
        if (addr != MAP_FAILED) ::munmap(addr, bytes);
    }
};

class Fd {
public:
    explicit Fd(int fd) : m_fd(fd) {}
    Fd(const Fd&) = delete;
    Fd& operator=(const Fd&) = delete;
    ~Fd()
    {
        if (m_fd >= 0) ::close(m_fd);
    }
    int get() const { return m_fd; }
    void reset(int fd)
    {
        if (m_fd >= 0) ::close(m_fd);
        m_fd = fd;
    }
    int release()
    {
        int f = m_fd;
        m_fd = -1;
        return f;
    }

private:
    int m_fd;
};

bool preadAll(int fd, void* buf, size_t n, uint64_t off)
{
    auto* p = static_cast<char*>(buf);
    while (n > 0) {
        const ssize_t r = ::pread(fd, p, n, off_t(off));
        if (r < 0 && errno == EINTR) continue;
        if (r <= 0) return false;
        p += r;
        n -= size_t(r);
        off += uint64_t(r);
    }
    return true;
}

// Opens a file and reads its header; the fd stays open for mapping.
Header openImage(const std::string& path, Fd& fd, uint64_t& fileBytes)
{
    fd.reset(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
    if (fd.get() < 0) throw InputError(path + ": cannot open memory image: " + std::strerror(errno));
    struct stat st;
    if (::fstat(fd.get(), &st) != 0 || !S_ISREG(st.st_mode)) throw InputError(path + ": not a regular file");
    fileBytes = uint64_t(st.st_size);
    uint8_t head[kHeaderBytes];
    const uint64_t n = std::min<uint64_t>(fileBytes, kHeaderBytes);
    if (!preadAll(fd.get(), head, size_t(n), 0)) throw InputError(path + ": cannot read memory image");
    return parseHeader(head, n, fileBytes, path);
}

} // namespace

void MemoryImage::adopt(Region r, const uint8_t* data, uint64_t size, uint32_t elementBytes,
                        std::shared_ptr<const void> keep)
{
    GRUG_CHECK(elementBytes > 0, "element size must be positive");
    RegionData& d = m_regions[int(r)];
    d.data = data;
    d.size = size;
    d.elementBytes = elementBytes;
    d.keep = std::move(keep);
    m_hashKnown = false;
}

void MemoryImage::layout()
{
    uint64_t next = kFirstBase;
    for (auto& d : m_regions) {
        d.base = next;
        next += alignUp(d.size);
        if (d.size == 0) next += kRegionAlign; // distinct, never-valid addresses
    }
    m_hashKnown = false;
}

uint64_t MemoryImage::totalBytes() const
{
    uint64_t n = 0;
    for (const auto& d : m_regions) n += d.size;
    return n;
}

uint64_t MemoryImage::tableBytes() const
{
    uint64_t n = 0;
    for (int i = 0; i < kRegionCount; ++i)
        if (isTableRegion(Region(i))) n += m_regions[i].size;
    return n;
}

uint32_t MemoryImage::tableRecord(const uint32_t cell[3], int* reads) const
{
    const GridSpace g = constants.grid();
    const TableLayout t = constants.tableLayout();
    for (int a = 0; a < 3; ++a) GRUG_CHECK(cell[a] < g.cells[a], "table lookup of a cell outside the grid");
    if (reads) *reads = 1;
    if (t.encoding == TableEncoding::Direct)
        return loadU32(at(Region::HashTable, base(Region::HashTable) + g.hash(cell[0], cell[1], cell[2]) * 4, 4));
    const uint32_t n = t.level1Bytes();
    const uint8_t* p =
        at(Region::TableBricks, base(Region::TableBricks) + t.brickIndex(cell[0], cell[1], cell[2]) * n, n);
    uint32_t block = loadU32(p);
    if (t.encoding == TableEncoding::BrickKd) {
        if (block & 1u) {
            const uint32_t m = t.brickEdge() - 1;
            const uint32_t local[3] = {cell[0] & m, cell[1] & m, cell[2] & m};
            return decodeBrickTree(p, t.brickLog2, t.recordBits, local);
        }
        block = loadU32(p + 4);
    } else if (block & kBrickUniform) {
        return block & ~kBrickUniform;
    }
    if (reads) *reads = 2;
    return loadU32(
        at(Region::TableCells, base(Region::TableCells) + t.blockEntry(block, cell[0], cell[1], cell[2]) * 4, 4));
}

uint64_t MemoryImage::computeContentHash() const
{
    Fnv1a h;
    h.add(constants);
    for (int i = 0; i < kRegionCount; ++i) {
        const RegionData& d = m_regions[i];
        // A region added after layout 2 counts only when it holds bytes: an image without
        // it (a direct table's) has the hash it had before the region existed.
        if (i >= int(kFirstLaterRegion) && d.size == 0) continue;
        h.add(d.base);
        h.add(uint64_t(d.size));
        h.addWordRuns(d.data, d.size); // = addBytes, faster on the hash table
    }
    return h.value();
}

uint64_t MemoryImage::contentHash() const
{
    if (!m_hashKnown || std::memcmp(&m_hashConstants, &constants, sizeof constants) != 0) {
        m_hash = computeContentHash();
        m_hashConstants = constants;
        m_hashKnown = true;
    }
    return m_hash;
}

// Calls sink(data, bytes) for every byte of the file but the trailer, in order.
template <typename Sink> void MemoryImage::emitFile(Sink&& sink) const
{
    const std::string man = manifest.dump();
    std::string head;
    head.append(kMagic, 8);
    put(head, kImageFormatVersion);
    put(head, uint32_t(kRegionCount));
    put(head, uint64_t(sizeof(ImageConstants)));
    put(head, constants);
    uint64_t offset = alignUp(kHeaderBytes);
    uint64_t offsets[kRegionCount];
    for (int i = 0; i < kRegionCount; ++i) {
        const auto& d = m_regions[i];
        offsets[i] = offset;
        put(head, uint32_t(i));
        put(head, uint32_t(0));
        put(head, d.base);
        put(head, d.size);
        put(head, uint64_t(d.elementBytes));
        put(head, offset);
        put(head, d.size);
        offset = alignUp(offset + d.size);
    }
    // The manifest follows the last payload directly.
    const uint64_t manifestOffset = offsets[kRegionCount - 1] + m_regions[kRegionCount - 1].size;
    put(head, contentHash());
    put(head, manifestOffset);
    put(head, uint64_t(man.size()));
    put(head, manifestOffset + man.size() + 8);
    GRUG_CHECK(head.size() == kHeaderBytes, "image header is " << head.size() << " bytes");
    sink(head.data(), head.size());
    uint64_t at = head.size();
    for (int i = 0; i < kRegionCount; ++i) {
        while (at < offsets[i]) {
            const uint64_t pad = std::min<uint64_t>(offsets[i] - at, kRegionAlign);
            sink(kZeros, pad);
            at += pad;
        }
        if (m_regions[i].size) sink(m_regions[i].data, m_regions[i].size);
        at += m_regions[i].size;
    }
    sink(man.data(), man.size());
}

uint64_t MemoryImage::checksum() const
{
    LaneHash64 h;
    emitFile([&](const void* p, uint64_t n) { h.add(p, size_t(n)); });
    return h.value();
}

void MemoryImage::save(const std::string& path) const
{
    const std::string tmp = path + ".tmp." + std::to_string(::getpid());
    Fd fd(::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644));
    if (fd.get() < 0) throw InputError(path + ": cannot write memory image: " + std::strerror(errno));
    bool ok = true;
    int err = 0;
    auto write = [&](const void* data, uint64_t n) {
        const char* p = static_cast<const char*>(data);
        while (ok && n > 0) {
            const ssize_t w = ::write(fd.get(), p, size_t(std::min<uint64_t>(n, uint64_t(1) << 30)));
            if (w < 0 && errno == EINTR) continue;
            if (w <= 0) {
                ok = false;
                err = w < 0 ? errno : ENOSPC;
                return;
            }
            p += w;
            n -= uint64_t(w);
        }
    };
    LaneHash64 h;
    emitFile([&](const void* p, uint64_t n) {
        h.add(p, size_t(n));
        write(p, n);
    });
    const uint64_t trailer = h.value();
    write(&trailer, 8);
    if (::close(fd.release()) != 0 && ok) {
        ok = false;
        err = errno;
    }
    if (!ok) {
        std::remove(tmp.c_str());
        throw InputError(path + ": write failed: " + std::strerror(err));
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
        std::remove(tmp.c_str());
        throw InputError(path + ": cannot rename into place: " + ec.message());
    }
}

ImageFileInfo MemoryImage::peek(const std::string& path)
{
    ImageFileInfo info;
    Fd fd(-1);
    try {
        const Header h = openImage(path, fd, info.fileBytes);
        info.version = h.version;
        info.contentHash = h.contentHash;
        info.constants = h.constants;
        std::string man(size_t(h.manifestBytes), '\0');
        if (!preadAll(fd.get(), man.data(), man.size(), h.manifestOffset))
            throw InputError(path + ": cannot read the manifest");
        try {
            info.manifest = nlohmann::json::parse(man);
        } catch (const std::exception& e) {
            throw InputError(path + ": bad manifest: " + e.what());
        }
    } catch (const InputError&) {
        // An image of another version: say which, so a listing can show it.
        uint32_t v = 0;
        char magic[8];
        if (fd.get() >= 0 && info.fileBytes >= 12 && preadAll(fd.get(), magic, 8, 0) &&
            std::memcmp(magic, kMagic, 8) == 0 && preadAll(fd.get(), &v, 4, 8) && v != kImageFormatVersion) {
            info.version = v;
            return info;
        }
        throw;
    }
    return info;
}

MemoryImage MemoryImage::load(const std::string& path, int threads)
{
    Fd fd(-1);
    uint64_t fileBytes = 0;
    const Header h = openImage(path, fd, fileBytes);
    // Every offset was checked against the file's size: the mapping cannot fault unless
    // the file is truncated while mapped (cache files are replaced by rename, never cut).
    auto map = std::make_shared<Mapping>();
    map->bytes = size_t(fileBytes);
    map->addr = ::mmap(nullptr, map->bytes, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd.get(), 0);
    if (map->addr == MAP_FAILED) throw InputError(path + ": cannot map memory image: " + std::strerror(errno));
    const auto* base = static_cast<const uint8_t*>(map->addr);
    uint64_t stored;
    std::memcpy(&stored, base + fileBytes - 8, 8);
    if (laneHash64(base, size_t(fileBytes - 8), threads) != stored)
        throw InputError(path + ": memory image checksum mismatch (corrupt file)");

    MemoryImage img;
    img.constants = h.constants;
    try {
        img.manifest = nlohmann::json::parse(base + h.manifestOffset, base + h.manifestOffset + h.manifestBytes);
    } catch (const std::exception& e) {
        throw InputError(path + ": bad manifest: " + e.what());
    }
    for (int i = 0; i < kRegionCount; ++i) {
        const Entry& e = h.entries[i];
        img.adopt(Region(i), base + e.offset, e.size, uint32_t(e.elementBytes), map);
        img.m_regions[i].base = e.base;
    }
    img.m_mapped = true;
    img.m_hash = h.contentHash;
    img.m_hashConstants = img.constants;
    img.m_hashKnown = true;
    return img;
}

nlohmann::json MemoryImage::describe() const
{
    nlohmann::json j = manifest;
    j["format_version"] = kImageFormatVersion;
    if (constants.hasGrug && j.contains("grug_build")) {
        // From the constants, not the stored manifest, so an image cached before these
        // stats existed reports them too.
        const GridSpace g = constants.grid();
        nlohmann::json& gb = j["grug_build"];
        gb["grid_fit"] = gridFitName(g.fitMode);
        gb["cells"] = {g.cells[0], g.cells[1], g.cells[2]};
        gb["cells_inside_fraction"] = g.cellsInsideFraction(constants.sceneBox());
        gb["table_mb"] = double(tableBytes()) / double(1 << 20);
        const TableLayout t = constants.tableLayout();
        gb["table"] = tableEncodingName(t.encoding);
        if (t.bricked()) {
            // Level-2 blocks = non-uniform bricks; the rest take one read.
            gb["table_brick"] = t.brickEdge();
            gb["table_bricks"] = t.brickCount();
            gb["table_blocks"] = size(Region::TableCells) / (uint64_t(kTableEntryBytes) * t.cellsPerBrick());
        }
    }
    nlohmann::json regions = nlohmann::json::object();
    for (int i = 0; i < kRegionCount; ++i) {
        const auto& d = m_regions[i];
        regions[regionName(Region(i))] = {{"base", d.base},
                                          {"bytes", d.size},
                                          {"element_bytes", d.elementBytes},
                                          {"elements", d.size / d.elementBytes}};
    }
    j["regions"] = regions;
    j["total_bytes"] = totalBytes();
    j["content_hash"] = hex64(contentHash());
    return j;
}

} // namespace grug
