// Atomic result files: temp file in the same folder, fsync, rename (POSIX).
#include "AtomicFile.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "geometry/Error.h"

namespace grug {

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what, int err)
{
    throw InputError("cannot write " + path + ": " + what + ": " + std::strerror(err));
}

// Folder part of a path, for the directory fsync; "." for a bare file name.
std::string parentDir(const std::string& path)
{
    const auto slash = path.find_last_of('/');
    if (slash == std::string::npos) return ".";
    if (slash == 0) return "/";
    return path.substr(0, slash);
}

// fsync of the folder makes the rename itself durable. Best effort: some
// filesystems refuse to fsync a directory, and the result is already in place.
void syncDir(const std::string& dir)
{
    const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) return;
    (void)::fsync(fd);
    ::close(fd);
}

// fsync + close a file descriptor; returns 0 or the errno of the first failure.
int syncAndClose(int fd)
{
    int err = 0;
    if (::fsync(fd) != 0) err = errno;
    if (::close(fd) != 0 && err == 0) err = errno;
    return err;
}

} // namespace

std::string tempPathFor(const std::string& finalPath)
{
    return finalPath + ".tmp." + std::to_string(static_cast<long>(::getpid()));
}

// Devices, pipes and their symlinks (/dev/stdout) are written in place: renaming over
// them would replace the device with a file, and atomicity means nothing there.
static bool isSpecialTarget(const std::string& path)
{
    struct stat st;
    return ::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode);
}

void writeFileAtomic(const std::string& path, const std::string& bytes)
{
    if (isSpecialTarget(path)) {
        const int sfd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
        if (sfd < 0) fail(path, "cannot open", errno);
        size_t off = 0;
        while (off < bytes.size()) {
            const ssize_t n = ::write(sfd, bytes.data() + off, bytes.size() - off);
            if (n < 0) {
                if (errno == EINTR) continue;
                const int err = errno;
                ::close(sfd);
                fail(path, "write failed", err);
            }
            off += size_t(n);
        }
        ::close(sfd);
        return;
    }
    const std::string tmp = tempPathFor(path);
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd < 0) fail(path, "cannot create temp file " + tmp, errno);

    const char* p = bytes.data();
    size_t left = bytes.size();
    while (left > 0) {
        const ssize_t n = ::write(fd, p, left);
        if (n < 0) {
            if (errno == EINTR) continue;
            const int err = errno;
            ::close(fd);
            std::remove(tmp.c_str());
            fail(path, "write failed", err);
        }
        p += n;
        left -= static_cast<size_t>(n);
    }
    if (const int err = syncAndClose(fd); err != 0) {
        std::remove(tmp.c_str());
        fail(path, "fsync failed", err);
    }
    if (::rename(tmp.c_str(), path.c_str()) != 0) {
        const int err = errno;
        std::remove(tmp.c_str());
        fail(path, "rename from " + tmp + " failed", err);
    }
    syncDir(parentDir(path));
}

// Writes all of bytes to fd; returns 0 or the errno of the failure.
static int writeAll(int fd, const char* p, size_t left)
{
    while (left > 0) {
        const ssize_t n = ::write(fd, p, left);
        if (n < 0) {
            if (errno == EINTR) continue;
            return errno;
        }
        p += n;
        left -= static_cast<size_t>(n);
    }
    return 0;
}

AtomicStreamFile::AtomicStreamFile(const std::string& path) : m_path(path)
{
    if (!isSpecialTarget(path)) m_tmp = tempPathFor(path);
    const std::string& open = m_tmp.empty() ? m_path : m_tmp;
    m_fd = ::open(open.c_str(), O_WRONLY | O_CLOEXEC | (m_tmp.empty() ? 0 : O_CREAT | O_TRUNC), 0666);
    if (m_fd < 0) fail(path, m_tmp.empty() ? "cannot open" : "cannot create temp file " + m_tmp, errno);
}

AtomicStreamFile::~AtomicStreamFile()
{
    if (m_fd < 0) return;
    ::close(m_fd);
    if (!m_tmp.empty()) std::remove(m_tmp.c_str());
}

void AtomicStreamFile::write(const char* bytes, size_t n)
{
    m_buffer.append(bytes, n);
    if (m_buffer.size() >= (1u << 20)) flush();
}

void AtomicStreamFile::flush()
{
    if (const int err = writeAll(m_fd, m_buffer.data(), m_buffer.size()); err != 0) fail(m_path, "write failed", err);
    m_buffer.clear();
}

void AtomicStreamFile::commit()
{
    flush();
    const int fd = m_fd;
    m_fd = -1;
    if (m_tmp.empty()) {
        ::close(fd);
        return;
    }
    if (const int err = syncAndClose(fd); err != 0) {
        std::remove(m_tmp.c_str());
        fail(m_path, "fsync failed", err);
    }
    if (::rename(m_tmp.c_str(), m_path.c_str()) != 0) {
        const int err = errno;
        std::remove(m_tmp.c_str());
        fail(m_path, "rename from " + m_tmp + " failed", err);
    }
    syncDir(parentDir(m_path));
}

void commitFileAtomic(const std::string& tmpPath, const std::string& finalPath)
{
    // The writer has closed the file; reopening it is enough to fsync its data.
    const int fd = ::open(tmpPath.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        const int err = errno;
        std::remove(tmpPath.c_str());
        fail(finalPath, "cannot open temp file " + tmpPath, err);
    }
    if (const int err = syncAndClose(fd); err != 0) {
        std::remove(tmpPath.c_str());
        fail(finalPath, "fsync failed", err);
    }
    if (::rename(tmpPath.c_str(), finalPath.c_str()) != 0) {
        const int err = errno;
        std::remove(tmpPath.c_str());
        fail(finalPath, "rename from " + tmpPath + " failed", err);
    }
    syncDir(parentDir(finalPath));
}

namespace {

// Creates and removes `probe`; returns 0 or the errno of the failure.
int probeCreate(const std::string& probe)
{
    const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0) return errno;
    ::close(fd);
    std::remove(probe.c_str());
    return 0;
}

[[noreturn]] void failCheck(const std::string& what, const std::string& path, const std::string& why)
{
    throw InputError(what + " " + path + ": " + why);
}

} // namespace

void checkFileWritable(const std::string& path, const std::string& what)
{
    namespace fs = std::filesystem;
    std::error_code ec;
    if (path.empty()) failCheck(what, "\"\"", "empty path");
    const fs::file_status st = fs::status(path, ec);
    if (fs::is_directory(st)) failCheck(what, path, "is a folder, not a file");
    if (fs::exists(st) && !fs::is_regular_file(st)) return; // device or pipe: written in place
    const std::string dir = parentDir(path);
    if (!fs::is_directory(dir, ec)) failCheck(what, path, "cannot be written: folder " + dir + " does not exist");
    if (const int err = probeCreate(tempPathFor(path) + ".probe"))
        failCheck(what, path,
                  std::string("cannot be written: cannot create a file in ") + dir + ": " + std::strerror(err));
}

void checkFolderWritable(const std::string& dir, const std::string& what)
{
    namespace fs = std::filesystem;
    std::error_code ec;
    if (dir.empty()) failCheck(what, "\"\"", "empty path");
    fs::path p = fs::absolute(dir, ec).lexically_normal();
    if (ec) failCheck(what, dir, ec.message());
    while (!fs::exists(p, ec) && p.has_parent_path() && p != p.parent_path()) p = p.parent_path();
    if (!fs::is_directory(p, ec)) failCheck(what, dir, "cannot be created: " + p.string() + " is not a folder");
    const std::string probe = (p / (".grugsim-probe." + std::to_string(static_cast<long>(::getpid())))).string();
    if (const int err = probeCreate(probe))
        failCheck(what, dir,
                  std::string("cannot be written: cannot create a file in ") + p.string() + ": " + std::strerror(err));
}

} // namespace grug
