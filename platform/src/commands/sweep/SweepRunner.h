// What every sweep backend shares (SweepCommand.cpp: local; SweepSlurm.cpp: a Slurm
// job array): the output folder's layout, one point's run from start to its
// finished folder or failure record, and running external commands. No SystemC:
// every point is a `grugsim run` process of its own.
#pragma once

#include <filesystem>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <sys/types.h>

#include "SweepSpec.h"

namespace grug::sweep {

namespace fs = std::filesystem;

// Seconds between the sweep's progress lines when stderr is not a terminal.
constexpr double kSweepLogIntervalS = 10.0;

struct PointRun {
    size_t point = 0;
    fs::path tmp; // DIR/points/<id>.tmp.<pid of the process that started the run>
    pid_t pid = -1;
};

struct Layout {
    fs::path dir, points, cache, slurm;
    explicit Layout(const std::string& out)
        : dir(out), points(dir / "points"), cache(dir / "cache"), slurm(dir / "slurm")
    {
    }
};

struct Captured {
    int code = 0;
    std::string out, err;
};

struct Tally {
    size_t done = 0, failed = 0, total = 0;
};

// The last maxBytes of a file (a failed run's stderr).
std::string tail(const fs::path& p, size_t maxBytes);
std::string fmtSeconds(double s);
bool pointFinished(const fs::path& pointsDir, const std::string& id);
std::string selfPath(const std::string& fallback);
void removeStaleTemps(const fs::path& pointsDir);
std::pair<std::vector<size_t>, std::vector<size_t>> imageWaves(const std::vector<SweepPoint>& points,
                                                               const std::vector<size_t>& pending);
PointRun startPoint(const std::string& self, const SweepSpec& spec, const std::vector<SweepPoint>& points, size_t i,
                    const fs::path& pointsDir, const fs::path& cacheDir);
int exitCodeOf(int status);
std::string withLastLine(const std::string& how, const std::string& text);
std::string failureReason(int status, const std::string& stderrText);
bool finishPoint(const PointRun& r, const SweepPoint& p, int status, const fs::path& pointsDir, std::string* why);
std::string recordedFailure(const fs::path& failedFile);
std::vector<size_t> pendingPoints(const std::vector<SweepPoint>& points, const fs::path& pointsDir);
Tally tally(const std::vector<SweepPoint>& points, const fs::path& pointsDir);
std::string nPoints(size_t n);

// External commands (sbatch, squeue).
bool onPath(const std::string& name);
Captured capture(const std::vector<std::string>& args);
std::string trim(std::string s);
std::string shellQuote(const std::string& s);

} // namespace grug::sweep
