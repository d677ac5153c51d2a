#include "SweepCommand.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "AtomicFile.h"
#include "Progress.h"
#include "SweepSpec.h"
#include "geometry/Error.h"

#include "SweepResults.h"
#include "SweepRunner.h"
#include "SweepSlurm.h"

namespace grug {

namespace sweep {
namespace {

int localSweep(const SweepOptions& opt, const SweepSpec& spec, const std::vector<SweepPoint>& points, const Layout& L)
{
    if (const std::string job = liveSlurmJob(L, false); !job.empty())
        throw InputError("sweep: " + L.dir.string() + " has Slurm job " + job +
                         " queued or running; wait for it (re-run with --backend slurm) or scancel it first");
    removeStaleTemps(L.points);
    const std::string self = selfPath(opt.self);

    const std::vector<size_t> pending = pendingPoints(points, L.points);
    size_t done = points.size() - pending.size(), failed = 0;
    if (done) std::printf("sweep: %zu already finished, %zu to run\n", done, pending.size());
    std::fflush(stdout);
    const auto [first, rest] = imageWaves(points, pending);

    const bool tty = isatty(2) != 0;
    const auto start = std::chrono::steady_clock::now();
    auto lastLine = start - std::chrono::hours(1);
    size_t ranNow = 0;
    const size_t total = points.size();
    // A terminal gets one line redrawn in place; a log a plain line at most every
    // kSweepLogIntervalS (the first at once), so a batch log shows the ETA too.
    auto progress = [&] {
        const auto now = std::chrono::steady_clock::now();
        if (!tty && std::chrono::duration<double>(now - lastLine).count() < kSweepLogIntervalS) return;
        lastLine = now;
        const double el = std::chrono::duration<double>(now - start).count();
        const size_t left = total - done - failed;
        std::string eta = ranNow ? fmtSeconds(el / double(ranNow) * double(left) / double(std::max(1, opt.jobs))) : "?";
        std::fprintf(stderr, "%ssweep: %zu done, %zu failed, %zu total, ETA %s%s", tty ? "\r" : "", done, failed, total,
                     eta.c_str(), tty ? "   " : "\n");
        std::fflush(stderr);
    };

    const int jobs = std::max(1, opt.jobs);
    std::map<pid_t, PointRun> running;

    auto reap = [&] {
        int status = 0;
        const pid_t pid = waitpid(-1, &status, 0);
        if (pid < 0) return;
        auto it = running.find(pid);
        if (it == running.end()) return;
        const PointRun r = it->second;
        running.erase(it);
        ++ranNow;
        const SweepPoint& p = points[r.point];
        std::string why;
        if (finishPoint(r, p, status, L.points, &why)) {
            ++done;
        } else {
            ++failed;
            if (tty) std::fprintf(stderr, "\n");
            std::fprintf(stderr, "sweep: point %s failed (%s)\n", p.id.c_str(), why.c_str());
        }
        progress();
    };

    progress();
    for (const std::vector<size_t>* wave : {&first, &rest}) {
        for (size_t i : *wave) {
            while (int(running.size()) >= jobs) reap();
            const PointRun r = startPoint(self, spec, points, i, L.points, L.cache);
            running[r.pid] = r;
        }
        while (!running.empty()) reap(); // images of this wave are cached before the next starts
    }
    if (tty) std::fprintf(stderr, "\n");

    writeResults(spec, points, L.dir);
    std::printf("sweep: %zu done, %zu failed of %zu; results: %s\n", done, failed, total,
                (L.dir / "results.csv").c_str());
    return failed ? 1 : 0;
}

// `--run-point ID`: one point through the same path as a local run (what a
// Slurm array task executes). Exit 0 when the point is finished, 1 when it failed.
int runOnePoint(const SweepOptions& opt, const SweepSpec& spec, const std::vector<SweepPoint>& points, const Layout& L)
{
    size_t i = 0;
    while (i < points.size() && points[i].id != opt.runPoint) ++i;
    if (i == points.size())
        throw InputError("sweep: --run-point " + opt.runPoint + ": no such point in " + opt.specFile +
                         " (see --dry-run)");
    const SweepPoint& p = points[i];
    if (pointFinished(L.points, p.id)) {
        std::printf("sweep: point %s already finished\n", p.id.c_str());
        return 0;
    }
    const PointRun r = startPoint(selfPath(opt.self), spec, points, i, L.points, L.cache);
    int status = 0;
    while (waitpid(r.pid, &status, 0) < 0 && errno == EINTR) {
    }
    std::string why;
    if (finishPoint(r, p, status, L.points, &why)) {
        std::printf("sweep: point %s done\n", p.id.c_str());
        return 0;
    }
    std::fprintf(stderr, "sweep: point %s failed (%s); see %s\n", p.id.c_str(), why.c_str(),
                 (L.points / (p.id + ".failed")).c_str());
    return 1;
}

} // namespace
} // namespace sweep

int sweepCommand(const SweepOptions& opt)
{
    using namespace sweep;
    // The runner waits for its own children: an inherited SIG_IGN for SIGCHLD would
    // make the kernel reap them first (waitpid fails with ECHILD and looks like success).
    ::signal(SIGCHLD, SIG_DFL);
    const bool slurm = opt.backend == "slurm";
    if (!slurm && opt.backend != "local")
        throw InputError("sweep: unknown --backend '" + opt.backend + "' (expected local or slurm)");
    // sbatch options the backend sets itself, or that would make its job untrackable
    // (another cluster's job ids are not visible to a plain squeue).
    for (const std::string& a : opt.sbatchArgs)
        for (const char* own : {"--array", "-a", "--output", "-o", "--error", "-e", "--parsable", "--clusters", "-M",
                                "--wrap", "--job-name", "-J"}) {
            const std::string o = own;
            const bool isLong = o.size() > 2;
            if (a == o || (isLong && a.rfind(o + "=", 0) == 0) || (!isLong && a.size() > 2 && a.rfind(o, 0) == 0))
                throw InputError("sweep: --sbatch-arg " + a + ": " + o +
                                 " is set by the slurm backend (or would hide the job from it); not allowed");
        }
    if (!slurm && (!opt.slurmPartition.empty() || !opt.slurmTime.empty() || !opt.sbatchArgs.empty() || opt.noWait ||
                   opt.slurmMaxArraySet))
        throw InputError("sweep: --slurm-partition, --slurm-time, --slurm-max-array, --sbatch-arg and --no-wait need "
                         "--backend slurm");
    const SweepSpec spec = SweepSpec::fromFile(opt.specFile);
    const std::vector<SweepPoint> points = spec.expand(); // throws for invalid points: exit 2 before any run
    if (!opt.runPoint.empty()) {
        if (opt.dryRun) throw InputError("sweep: --run-point runs a point; it does not go with --dry-run");
        if (opt.outDir.empty()) throw InputError("sweep: --run-point needs --out DIR");
        const Layout L(opt.outDir);
        fs::create_directories(L.points);
        fs::create_directories(L.cache);
        return runOnePoint(opt, spec, points, L);
    }
    std::printf("sweep: %zu points\n", points.size());
    if (opt.dryRun) {
        for (const SweepPoint& p : points) {
            std::printf("%s", p.id.c_str());
            for (const auto& [k, v] : p.overrides) std::printf(" %s=%s", k.c_str(), v.c_str());
            std::printf("\n");
        }
        return 0;
    }
    std::fflush(stdout);
    if (opt.outDir.empty()) throw InputError("sweep: --out DIR is required (except with --dry-run)");
    for (const char* tool : {"sbatch", "squeue"})
        if (slurm && !onPath(tool))
            throw InputError(std::string("sweep: --backend slurm needs the Slurm command `") + tool +
                             "`, which is not on PATH");
    if (slurm && opt.outDir.find('%') != std::string::npos)
        throw InputError("sweep: --out " + opt.outDir +
                         ": '%' in the folder name would be expanded by Slurm in the "
                         "task log paths; choose another name");
    const Layout L(opt.outDir);
    fs::create_directories(L.points);
    fs::create_directories(L.cache);
    // One runner per folder: a second one would delete the first one's temp folders.
    // (Slurm array tasks, --run-point, do not take the lock.) Held until exit.
    const fs::path lockFile = L.dir / ".lock";
    const int lockFd = ::open(lockFile.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
    if (lockFd < 0) throw InputError("sweep: cannot create " + lockFile.string() + ": " + std::strerror(errno));
    if (::flock(lockFd, LOCK_EX | LOCK_NB) != 0)
        throw InputError("sweep: " + L.dir.string() + " is in use by another `grugsim sweep` (it holds " +
                         lockFile.string() + "); wait for it or stop it first");
    return slurm ? slurmSweep(opt, spec, points, L) : localSweep(opt, spec, points, L);
}

} // namespace grug
