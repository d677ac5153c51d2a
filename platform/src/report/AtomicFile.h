// Atomic result files. Every result grugsim writes goes to "<path>.tmp.<pid>" in
// the same folder, is fsynced, then renamed over <path>. rename() within one
// filesystem is atomic, so a killed or crashed run leaves either the old file or
// the complete new one under the final name, never a half-written result.
#pragma once

#include <string>

namespace grug {

// Writes `bytes` to `path` atomically. Throws InputError naming the path on any
// failure; the temp file is removed first.
void writeFileAtomic(const std::string& path, const std::string& bytes);

// fsync + rename of a finished temp file, for writers that need a real file of
// their own (OpenEXR). Throws InputError naming finalPath on failure; tmpPath is
// removed then.
void commitFileAtomic(const std::string& tmpPath, const std::string& finalPath);

// A result written piece by piece (a hits file of any length), with the same rule: the
// pieces go to the temp name and commit() renames it over `path`; a writer destroyed
// before commit() removes its temp file, so a failed run leaves no half-written result.
// A device or pipe (/dev/stdout) is written in place. Errors are InputErrors naming path.
class AtomicStreamFile {
public:
    explicit AtomicStreamFile(const std::string& path);
    ~AtomicStreamFile();
    AtomicStreamFile(const AtomicStreamFile&) = delete;
    AtomicStreamFile& operator=(const AtomicStreamFile&) = delete;
    void write(const char* bytes, size_t n);
    void commit();

private:
    void flush();
    std::string m_path, m_tmp; // m_tmp empty: written in place
    int m_fd = -1;
    std::string m_buffer;
};

// The "<path>.tmp.<pid>" name. The pid keeps two runs writing the same result
// from sharing a temp file.
std::string tempPathFor(const std::string& finalPath);

// Before any work: can a result be written to `path` later? Creates and removes a
// probe file (the temp name) in its folder; devices and pipes are not probed.
// Throws InputError "<what> <path>: ..." when the folder is missing, `path` is a
// folder, or the folder refuses a new file.
void checkFileWritable(const std::string& path, const std::string& what);

// The same for a result folder: an existing one must take a new file; a missing one
// must be creatable (its nearest existing ancestor is a folder that takes a file).
void checkFolderWritable(const std::string& dir, const std::string& what);

} // namespace grug
