#include "image/ImageCache.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "geometry/Error.h"

namespace fs = std::filesystem;

namespace grug {

namespace {

bool isKey(const std::string& s)
{
    return s.size() == 16 && std::all_of(s.begin(), s.end(), [](char c) { return std::isxdigit((unsigned char)c); });
}

// "img-<key>.grugimg" -> key, else "".
std::string keyOfImage(const std::string& name)
{
    const std::string pre = "img-", post = ".grugimg";
    if (name.size() != pre.size() + 16 + post.size() || name.compare(0, pre.size(), pre) != 0 ||
        name.compare(name.size() - post.size(), post.size(), post) != 0)
        return "";
    const std::string key = name.substr(pre.size(), 16);
    return isKey(key) ? key : "";
}

int64_t mtimeNs(const struct stat& st)
{
    return int64_t(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
}

// An exclusive flock on <dir>/.lock for the object's lifetime (none if it cannot be had:
// a read-only folder cannot be pruned anyway).
class FolderLock {
public:
    explicit FolderLock(const std::string& dir)
    {
        m_fd = ::open((fs::path(dir) / ".lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
        if (m_fd >= 0)
            while (::flock(m_fd, LOCK_EX) != 0 && errno == EINTR) {
            }
    }
    FolderLock(const FolderLock&) = delete;
    FolderLock& operator=(const FolderLock&) = delete;
    ~FolderLock()
    {
        if (m_fd >= 0) ::close(m_fd); // releases the lock
    }

private:
    int m_fd = -1;
};

} // namespace

uint64_t parseByteSize(const std::string& text, const std::string& what)
{
    auto bad = [&]() {
        return InputError(what + "=" + text +
                          ": expected a size in bytes, optionally with K, M, G or T (powers of 1024), e.g. 4G");
    };
    size_t i = 0;
    while (i < text.size() && (std::isdigit((unsigned char)text[i]) || text[i] == '.')) ++i;
    const std::string number = text.substr(0, i);
    if (number.empty() || std::count(number.begin(), number.end(), '.') > 1 || number.front() == '.' ||
        number.back() == '.')
        throw bad();
    std::string unit;
    for (size_t k = i; k < text.size(); ++k) unit += char(std::toupper((unsigned char)text[k]));
    if (!unit.empty() && unit.front() == ' ') unit.erase(0, 1);
    int shift = 0;
    if (!unit.empty() && unit != "B") {
        const std::string prefixes = "KMGT";
        const size_t at = prefixes.find(unit[0]);
        if (at == std::string::npos) throw bad();
        const std::string rest = unit.substr(1);
        if (!(rest.empty() || rest == "B" || rest == "IB")) throw bad();
        shift = 10 * int(at + 1);
    }
    const double v = std::strtod(number.c_str(), nullptr) * std::ldexp(1.0, shift);
    if (!(v < 18446744073709549568.0)) throw bad(); // below 2^64
    if (number.find('.') == std::string::npos && shift == 0) {
        errno = 0;
        const unsigned long long n = std::strtoull(number.c_str(), nullptr, 10);
        if (errno != 0) throw bad();
        return uint64_t(n);
    }
    return uint64_t(std::llround(v));
}

uint64_t cacheCapBytes()
{
    const char* e = std::getenv(kCacheCapVariable);
    if (!e || !*e) return kDefaultCacheCapBytes;
    return parseByteSize(e, kCacheCapVariable);
}

std::string formatBytes(uint64_t bytes)
{
    static const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
    double v = double(bytes);
    int u = 0;
    while (v >= 1024.0 && u < 4) {
        v /= 1024.0;
        ++u;
    }
    char buf[32];
    if (u == 0)
        std::snprintf(buf, sizeof buf, "%llu B", (unsigned long long)bytes);
    else
        std::snprintf(buf, sizeof buf, "%.1f %s", v, units[u]);
    return buf;
}

std::vector<CacheEntry> listCache(const std::string& dir)
{
    std::vector<CacheEntry> out;
    std::error_code ec;
    fs::directory_iterator it(dir, ec), end;
    if (ec) return out;
    for (; it != end; it.increment(ec)) {
        if (ec) break;
        const std::string name = it->path().filename().string();
        const std::string key = keyOfImage(name);
        if (key.empty()) continue;
        struct stat st;
        if (::stat(it->path().c_str(), &st) != 0 || !S_ISREG(st.st_mode)) continue; // evicted meanwhile
        CacheEntry e;
        e.key = key;
        e.path = it->path().string();
        e.bytes = uint64_t(st.st_size);
        e.lastUseNs = mtimeNs(st);
        struct stat js;
        if (::stat((fs::path(dir) / ("img-" + key + ".json")).c_str(), &js) == 0) e.bytes += uint64_t(js.st_size);
        out.push_back(e);
    }
    std::sort(out.begin(), out.end(), [](const CacheEntry& a, const CacheEntry& b) {
        return a.lastUseNs != b.lastUseNs ? a.lastUseNs < b.lastUseNs : a.key < b.key;
    });
    return out;
}

uint64_t cacheBytes(const std::vector<CacheEntry>& entries)
{
    uint64_t n = 0;
    for (const auto& e : entries) n += e.bytes;
    return n;
}

void touchCacheEntry(const std::string& imagePath)
{
    (void)::utimensat(AT_FDCWD, imagePath.c_str(), nullptr, 0);
}

PruneResult pruneCache(const std::string& dir, uint64_t capBytes, const std::string& keepKey)
{
    PruneResult r;
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) return r;
    FolderLock lock(dir);
    // Temporaries of writers that died (a live writer renames its file within seconds).
    const auto now = fs::file_time_type::clock::now();
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (name.rfind("img-", 0) != 0 || name.find(".tmp.") == std::string::npos) continue;
        std::error_code e2;
        const auto t = fs::last_write_time(it->path(), e2);
        if (!e2 && now - t > std::chrono::hours(1) && fs::remove(it->path(), e2)) ++r.staleTemporaries;
    }
    const std::vector<CacheEntry> entries = listCache(dir);
    r.bytesBefore = cacheBytes(entries);
    uint64_t total = r.bytesBefore;
    for (const CacheEntry& e : entries) {
        if (total <= capBytes) break;
        if (e.key == keepKey) continue;
        if (::unlink(e.path.c_str()) != 0) {
            if (errno == ENOENT) total -= std::min(total, e.bytes); // another process evicted it
            continue;
        }
        ::unlink((fs::path(dir) / ("img-" + e.key + ".json")).c_str());
        total -= std::min(total, e.bytes);
        r.evicted.push_back(e);
    }
    r.bytesAfter = total;
    return r;
}

} // namespace grug
