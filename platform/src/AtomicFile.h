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

// The "<path>.tmp.<pid>" name. The pid keeps two runs writing the same result
// from sharing a temp file.
std::string tempPathFor(const std::string& finalPath);

} // namespace grug
