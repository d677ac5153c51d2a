// The Slurm backend; see SweepSlurm.h.
#include "SweepSlurm.h"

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

namespace grug::sweep {

namespace fs = std::filesystem;

namespace {

enum class JobState { Active, Gone, Unknown };

// Whether a Slurm job (every task of an array) is still queued or running.
JobState querySlurmJob(const std::string& job, std::string* why)
{
    const Captured c = capture({"squeue", "-h", "-j", job, "-o", "%i"});
    if (c.code == 0) return trim(c.out).empty() ? JobState::Gone : JobState::Active;
    // Purged from the controller's memory (MinJobAge after it ended).
    if (c.err.find("Invalid job id") != std::string::npos) return JobState::Gone;
    if (why) *why = trim(c.err.empty() ? c.out : c.err);
    return JobState::Unknown;
}

std::string readFirstLine(const fs::path& p)
{
    std::ifstream f(p);
    std::string s;
    std::getline(f, s);
    return trim(s);
}

// Polls squeue until the job has left the queue, showing the points of `ids`
// done and failed. Transient squeue errors are retried for a while.
void waitForSlurmJob(const SweepOptions& opt, const std::string& job, const std::vector<SweepPoint>& points,
                     const std::set<std::string>& ids, const Layout& L)
{
    const bool tty = isatty(2) != 0;
    const auto start = std::chrono::steady_clock::now();
    std::string last;
    auto lastContact = std::chrono::steady_clock::now();
    bool warned = false;
    for (;;) {
        std::string why;
        const JobState s = querySlurmJob(job, &why);
        const auto now = std::chrono::steady_clock::now();
        if (s == JobState::Unknown) {
            if (!warned) std::fprintf(stderr, "%ssweep: squeue failed (%s); retrying\n", tty ? "\n" : "", why.c_str());
            warned = true;
            if (std::chrono::duration<double>(now - lastContact).count() > 600)
                throw std::runtime_error("sweep: lost contact with Slurm for 10 minutes (" + why + "); job " + job +
                                         " may still be running: re-run the same command to wait for it again");
        } else {
            lastContact = now;
            warned = false;
        }
        size_t done = 0, failed = 0;
        for (const SweepPoint& p : points) {
            if (!ids.count(p.id)) continue;
            if (pointFinished(L.points, p.id))
                ++done;
            else if (fs::exists(L.points / (p.id + ".failed")))
                ++failed;
        }
        const double el = std::chrono::duration<double>(now - start).count();
        char line[160];
        std::snprintf(line, sizeof line, "sweep: job %s: %zu done, %zu failed, %zu submitted", job.c_str(), done,
                      failed, ids.size());
        if (tty) {
            std::fprintf(stderr, "\r%s, %s   ", line, fmtSeconds(el).c_str());
            std::fflush(stderr);
        } else if (line != last) {
            std::fprintf(stderr, "%s\n", line); // logs get a line per change, not per poll
        }
        last = line;
        if (s == JobState::Gone) break;
        std::this_thread::sleep_for(std::chrono::duration<double>(std::max(0.1, opt.slurmPollSeconds)));
    }
    if (tty) std::fprintf(stderr, "\n");
}

} // namespace

// A Slurm job recorded in DIR/slurm/job that is still queued or running, or "".
// When squeue cannot answer, strict throws; otherwise the job is taken as over.
std::string liveSlurmJob(const Layout& L, bool strict)
{
    const std::string job = readFirstLine(L.slurm / "job");
    if (job.empty()) return "";
    // Never guess: a job taken as over while it runs would have its temp folders
    // deleted and its points run twice.
    const std::string advice = "; if no such job runs any more, remove " + (L.slurm / "job").string();
    if (!onPath("squeue"))
        throw InputError("sweep: " + L.dir.string() + " records Slurm job " + job +
                         " but `squeue` is not on PATH to ask about it" + advice);
    std::string why;
    const JobState s = querySlurmJob(job, &why);
    if (s == JobState::Unknown) {
        const std::string msg =
            "sweep: cannot ask Slurm about job " + job + " (recorded in " + (L.slurm / "job").string() + "): " + why;
        if (strict) throw std::runtime_error(msg);
        throw InputError(msg + advice);
    }
    return s == JobState::Active ? job : "";
}

namespace {

// Waits for a job array, then gives a shared filesystem (NFS attribute caches) a
// moment to show the last renames of points neither finished nor failed.
void waitAndSettle(const SweepOptions& opt, const std::string& job, const std::vector<SweepPoint>& points,
                   const std::set<std::string>& jobIds, const Layout& L)
{
    waitForSlurmJob(opt, job, points, jobIds, L);
    auto unaccounted = [&] {
        size_t n = 0;
        for (const SweepPoint& p : points)
            n += jobIds.count(p.id) && !pointFinished(L.points, p.id) && !fs::exists(L.points / (p.id + ".failed"));
        return n;
    };
    for (int k = 0; k < 10 && unaccounted() > 0; ++k) std::this_thread::sleep_for(std::chrono::seconds(1));
}

// The job script: array task N runs the point on line N+1 of the list.
std::string sbatchScript(const SweepOptions& opt, const Layout& L, const fs::path& listFile)
{
    const std::string self = selfPath(opt.self);
    return "#!/bin/bash\n"
           "# Written by `grugsim sweep --backend slurm`: array task N runs the point on line N+1 of\n"
           "# points.txt through `grugsim sweep --run-point`, which writes DIR/points/<id>/ atomically.\n"
           "set -eu\n"
           "id=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" " +
           shellQuote(fs::absolute(listFile).string()) +
           ")\n"
           "if [ -z \"$id\" ]; then echo \"no point for array index $SLURM_ARRAY_TASK_ID\" >&2; exit 2; fi\n"
           "exec " +
           shellQuote(self) + " sweep " + shellQuote(fs::absolute(opt.specFile).string()) + " --out " +
           shellQuote(fs::absolute(L.dir).string()) + " --run-point \"$id\"\n";
}

// Submits one job array of `tasks` tasks; returns its job id.
std::string submitArray(const SweepOptions& opt, const Layout& L, const fs::path& scriptFile, size_t tasks)
{
    std::string array = "--array=0-" + std::to_string(tasks - 1);
    if (opt.jobsSet) array += "%" + std::to_string(std::max(1, opt.jobs));
    std::vector<std::string> args = {"sbatch", "--parsable", array, "--job-name=grugsim-sweep",
                                     "--output=" + fs::absolute(L.slurm / "logs" / "%A_%a.out").string()};
    if (!opt.slurmPartition.empty()) args.push_back("--partition=" + opt.slurmPartition);
    if (!opt.slurmTime.empty()) args.push_back("--time=" + opt.slurmTime);
    for (const std::string& a : opt.sbatchArgs) args.push_back(a);
    args.push_back(fs::absolute(scriptFile).string());
    const Captured c = capture(args);
    const std::string job = trim(c.out.substr(0, c.out.find(';'))); // --parsable: "jobid[;cluster]"
    if (c.code != 0 || job.empty() || job.find_first_not_of("0123456789") != std::string::npos)
        throw InputError("sweep: sbatch failed (exit " + std::to_string(c.code) +
                         "): " + trim(c.err.empty() ? c.out : c.err));
    return job;
}

// After the last array: what failed or went missing, and the exit code.
int reportSlurmEnd(const std::vector<SweepPoint>& points, const std::set<std::string>& ids, const Layout& L)
{
    const Tally t = tally(points, L.points);
    const size_t missing = t.total - t.done - t.failed;
    for (const SweepPoint& p : points)
        if (ids.count(p.id) && !pointFinished(L.points, p.id) && fs::exists(L.points / (p.id + ".failed")))
            std::fprintf(stderr, "sweep: point %s failed (%s); see %s\n", p.id.c_str(),
                         recordedFailure(L.points / (p.id + ".failed")).c_str(),
                         (L.points / (p.id + ".failed")).c_str());
    if (missing)
        std::fprintf(stderr,
                     "sweep: %s did not finish (cancelled, timed out or lost; see %s); re-run the same command "
                     "to resubmit\n",
                     nPoints(missing).c_str(), (L.slurm / "logs").c_str());
    std::printf("sweep: %zu done, %zu failed of %zu; results: %s\n", t.done, t.failed, t.total,
                (L.dir / "results.csv").c_str());
    return t.failed || missing ? 1 : 0;
}

} // namespace

int slurmSweep(const SweepOptions& opt, const SweepSpec& spec, const std::vector<SweepPoint>& points, const Layout& L)
{
    fs::create_directories(L.slurm / "logs");
    const fs::path jobFile = L.slurm / "job", listFile = L.slurm / "points.txt";
    std::set<std::string> ids; // every point this invocation waited for
    auto waitFor = [&](const std::string& job, const std::set<std::string>& jobIds) {
        waitAndSettle(opt, job, points, jobIds, L);
    };
    std::set<std::string> waitedFailed; // failed in a job waited for here: not resubmitted by this invocation
    if (const std::string job = liveSlurmJob(L, true); !job.empty()) {
        // An earlier submission (a crashed, killed or --no-wait runner) is still
        // queued or running: wait for it instead of submitting its points twice.
        std::set<std::string> earlier;
        std::ifstream f(listFile);
        for (std::string id; std::getline(f, id);)
            if (!trim(id).empty()) earlier.insert(trim(id));
        std::printf("sweep: Slurm job %s from an earlier submission is still queued or running (%s); %s\n", job.c_str(),
                    nPoints(earlier.size()).c_str(), opt.noWait ? "not waiting" : "waiting for it");
        if (opt.noWait) return 0;
        std::fflush(stdout);
        waitFor(job, earlier);
        ids.insert(earlier.begin(), earlier.end());
        for (const std::string& id : earlier)
            if (!pointFinished(L.points, id) && fs::exists(L.points / (id + ".failed"))) waitedFailed.insert(id);
    }
    removeStaleTemps(L.points); // no run can be writing: no recorded job is live
    std::vector<size_t> pending;
    for (size_t i : pendingPoints(points, L.points))
        if (!waitedFailed.count(points[i].id)) pending.push_back(i);
    const size_t done = points.size() - pendingPoints(points, L.points).size();
    if (done && !pending.empty()) std::printf("sweep: %zu already finished, %zu to run\n", done, pending.size());
    std::fflush(stdout);
    // One task per point, the first point of each new memory image at the front so it
    // tends to start (and cache the image) first; at most slurmMaxArray tasks per array,
    // the arrays one after another.
    std::vector<size_t> order;
    {
        const auto [first, rest] = imageWaves(points, pending);
        order = first;
        order.insert(order.end(), rest.begin(), rest.end());
    }
    const size_t chunk = std::max<size_t>(1, opt.slurmMaxArray);
    for (size_t from = 0; from < order.size(); from += chunk) {
        const size_t to = std::min(order.size(), from + chunk);
        std::set<std::string> chunkIds;
        std::string list;
        for (size_t k = from; k < to; ++k) {
            const SweepPoint& p = points[order[k]];
            list += p.id + "\n";
            chunkIds.insert(p.id);
            fs::remove(L.points / (p.id + ".failed")); // progress counts this submission's failures
        }
        writeFileAtomic(listFile.string(), list);
        const std::string script = sbatchScript(opt, L, listFile);
        const fs::path scriptFile = L.slurm / "sweep.sbatch";
        writeFileAtomic(scriptFile.string(), script);

        const std::string job = submitArray(opt, L, scriptFile, to - from);
        writeFileAtomic(jobFile.string(), job + "\n");
        const bool more = to < order.size();
        std::printf("sweep: submitted Slurm job array %s (%s%s); logs: %s\n", job.c_str(), nPoints(to - from).c_str(),
                    more ? (", " + std::to_string(order.size() - to) + " more after it").c_str() : "",
                    (L.slurm / "logs").c_str());
        if (opt.noWait) {
            std::printf("sweep: not waiting; re-run the same command to wait for job %s%s and aggregate "
                        "results.csv\n",
                        job.c_str(), more ? ", submit the rest" : "");
            return 0;
        }
        std::fflush(stdout);
        waitFor(job, chunkIds);
        ids.insert(chunkIds.begin(), chunkIds.end());
    }
    std::fflush(stdout);

    writeResults(spec, points, L.dir);
    return reportSlurmEnd(points, ids, L);
}

} // namespace grug::sweep
