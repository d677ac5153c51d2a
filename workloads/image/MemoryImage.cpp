#include "image/MemoryImage.h"

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <type_traits>

#include <unistd.h>

#include "geometry/Hash.h"

namespace grug {

static_assert(std::is_trivially_copyable<ImageConstants>::value, "constants are stored raw");

namespace {
constexpr char kMagic[8] = {'G', 'R', 'U', 'G', 'I', 'M', 'G', '\0'};

template <typename T>
void put(std::string& s, const T& v)
{
    s.append(reinterpret_cast<const char*>(&v), sizeof(T));
}

class Reader {
public:
    Reader(const std::string& data, const std::string& path) : m_data(data), m_path(path) {}
    template <typename T>
    T get(const char* what)
    {
        T v;
        need(sizeof(T), what);
        std::memcpy(&v, m_data.data() + m_pos, sizeof(T));
        m_pos += sizeof(T);
        return v;
    }
    void need(uint64_t n, const char* what) const
    {
        if (m_pos + n > m_data.size() || m_pos + n < m_pos)
            throw InputError(m_path + ": memory image is truncated (reading " + what + ")");
    }
    uint64_t pos() const { return m_pos; }
    void seek(uint64_t p) { m_pos = p; }

private:
    const std::string& m_data;
    const std::string& m_path;
    uint64_t m_pos = 0;
};
} // namespace

void MemoryImage::setRegion(Region r, std::vector<uint8_t> bytes, uint32_t elementBytes)
{
    GRUG_CHECK(elementBytes > 0, "element size must be positive");
    m_regions[int(r)].bytes = std::move(bytes);
    m_regions[int(r)].elementBytes = elementBytes;
}

void MemoryImage::layout()
{
    uint64_t next = kFirstBase;
    for (auto& d : m_regions) {
        d.base = next;
        next += (d.bytes.size() + kRegionAlign - 1) / kRegionAlign * kRegionAlign;
        if (d.bytes.empty()) next += kRegionAlign; // distinct, never-valid addresses
    }
}

uint64_t MemoryImage::totalBytes() const
{
    uint64_t n = 0;
    for (const auto& d : m_regions) n += d.bytes.size();
    return n;
}

std::string MemoryImage::serialise() const
{
    const std::string man = manifest.dump();
    std::string s;
    s.append(kMagic, 8);
    put(s, kImageFormatVersion);
    put(s, uint32_t(kRegionCount));
    put(s, uint64_t(sizeof(ImageConstants)));
    put(s, constants);
    uint64_t offset = s.size() + uint64_t(kRegionCount) * 48;
    for (int i = 0; i < kRegionCount; ++i) {
        const auto& d = m_regions[i];
        put(s, uint32_t(i));
        put(s, uint32_t(0));
        put(s, d.base);
        put(s, uint64_t(d.bytes.size()));
        put(s, uint64_t(d.elementBytes));
        put(s, offset);
        put(s, uint64_t(d.bytes.size()));
        offset += d.bytes.size();
    }
    for (const auto& d : m_regions) s.append(reinterpret_cast<const char*>(d.bytes.data()), d.bytes.size());
    put(s, uint64_t(man.size()));
    s.append(man);
    Fnv1a h;
    h.addBytes(s.data(), s.size());
    put(s, h.value());
    return s;
}

uint64_t MemoryImage::checksum() const
{
    const std::string s = serialise();
    uint64_t v;
    std::memcpy(&v, s.data() + s.size() - 8, 8);
    return v;
}

uint64_t MemoryImage::contentHash() const
{
    Fnv1a h;
    h.add(constants);
    for (const auto& d : m_regions) {
        h.add(d.base);
        h.add(uint64_t(d.bytes.size()));
        h.addBytes(d.bytes.data(), d.bytes.size());
    }
    return h.value();
}

void MemoryImage::save(const std::string& path) const
{
    const std::string body = serialise();
    const std::string tmp = path + ".tmp." + std::to_string(::getpid());
    {
        std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
        if (!f) throw InputError(path + ": cannot write memory image");
        f.write(body.data(), std::streamsize(body.size()));
        f.flush();
        if (!f) {
            std::remove(tmp.c_str());
            throw InputError(path + ": write failed (disk full?)");
        }
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
        std::remove(tmp.c_str());
        throw InputError(path + ": cannot rename into place: " + ec.message());
    }
}

MemoryImage MemoryImage::load(const std::string& path)
{
    std::ifstream f(path, std::ios::binary);
    if (!f) throw InputError(path + ": cannot open memory image");
    // One read of the whole file (an istreambuf_iterator copy costs ~15 instructions a byte).
    f.seekg(0, std::ios::end);
    const std::streamoff fileSize = f.tellg();
    if (fileSize < 0) throw InputError(path + ": cannot read memory image");
    f.seekg(0, std::ios::beg);
    std::string data(size_t(fileSize), '\0');
    if (!f.read(data.data(), fileSize)) throw InputError(path + ": cannot read memory image (short read)");
    if (data.size() < 8 + 8 || std::memcmp(data.data(), kMagic, 8) != 0)
        throw InputError(path + ": not a grugsim memory image (bad magic)");
    Reader rd(data, path);
    rd.seek(8);
    const auto version = rd.get<uint32_t>("version");
    if (version != kImageFormatVersion)
        throw InputError(path + ": memory image version " + std::to_string(version) +
                         ", this grugsim reads version " + std::to_string(kImageFormatVersion));
    {
        Fnv1a h;
        h.addBytes(data.data(), data.size() - 8);
        uint64_t stored;
        std::memcpy(&stored, data.data() + data.size() - 8, 8);
        if (stored != h.value()) throw InputError(path + ": memory image checksum mismatch (corrupt file)");
    }
    const auto count = rd.get<uint32_t>("region count");
    if (count != uint32_t(kRegionCount)) throw InputError(path + ": unexpected region count");
    const auto csize = rd.get<uint64_t>("constants size");
    if (csize != sizeof(ImageConstants)) throw InputError(path + ": unexpected constants size");
    MemoryImage img;
    img.constants = rd.get<ImageConstants>("constants");
    for (uint32_t i = 0; i < count; ++i) {
        const auto id = rd.get<uint32_t>("region id");
        const auto enc = rd.get<uint32_t>("region encoding");
        const auto base = rd.get<uint64_t>("region base");
        const auto size = rd.get<uint64_t>("region size");
        const auto elem = rd.get<uint64_t>("element size");
        const auto off = rd.get<uint64_t>("region offset");
        const auto stored = rd.get<uint64_t>("region stored size");
        if (id >= uint32_t(kRegionCount) || enc != 0 || stored != size || elem == 0 || elem > 1u << 20)
            throw InputError(path + ": bad region table entry " + std::to_string(i));
        const uint64_t here = rd.pos();
        rd.seek(off);
        rd.need(size, "region payload");
        auto& r = img.m_regions[id];
        r.base = base;
        r.elementBytes = uint32_t(elem);
        r.bytes.resize(size);
        if (size) std::memcpy(r.bytes.data(), data.data() + off, size);
        rd.seek(here);
    }
    uint64_t end = 0;
    for (const auto& r : img.m_regions) end += r.bytes.size();
    rd.seek(rd.pos() + end);
    const auto mlen = rd.get<uint64_t>("manifest length");
    rd.need(mlen, "manifest");
    try {
        img.manifest = nlohmann::json::parse(data.substr(rd.pos(), mlen));
    } catch (const std::exception& e) {
        throw InputError(path + ": bad manifest: " + e.what());
    }
    return img;
}

nlohmann::json MemoryImage::describe() const
{
    nlohmann::json j = manifest;
    j["format_version"] = kImageFormatVersion;
    nlohmann::json regions = nlohmann::json::object();
    for (int i = 0; i < kRegionCount; ++i) {
        const auto& d = m_regions[i];
        regions[regionName(Region(i))] = {{"base", d.base},
                                          {"bytes", d.bytes.size()},
                                          {"element_bytes", d.elementBytes},
                                          {"elements", d.bytes.size() / d.elementBytes}};
    }
    j["regions"] = regions;
    j["total_bytes"] = totalBytes();
    j["content_hash"] = hex64(contentHash());
    return j;
}

} // namespace grug
