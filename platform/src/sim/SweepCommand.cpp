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

namespace fs = std::filesystem;

namespace grug {

namespace {

std::string tail(const fs::path& p, size_t maxBytes)
{
    std::ifstream f(p, std::ios::binary);
    std::ostringstream ss;
    ss << f.rdbuf();
    const std::string s = ss.str();
    return s.size() > maxBytes ? s.substr(s.size() - maxBytes) : s;
}

std::string csvField(const std::string& s)
{
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
}

struct Column {
    const char* name;
    std::vector<const char*> path; // under schemes.<scheme>
    bool timed;
};

const std::vector<Column>& schemeColumns()
{
    static const std::vector<Column> c = {
        {"rays", {"rays"}, false},
        {"hits", {"hits"}, false},
        {"traversal_reads_per_ray", {"per_ray", "traversal_reads", "mean"}, false},
        {"reads_total", {"reads", "total"}, false},
        {"total_cycles", {"timed", "total_cycles"}, true},
        {"rays_per_second_modelled", {"timed", "rays_per_second_modelled"}, true},
        {"dram_bandwidth_gbps", {"timed", "dram", "bandwidth_gbps"}, true},
        {"noc_request_wait_mean_ns", {"timed", "interconnect", "request_wait", "mean_ns"}, true},
        {"table_memory_wait_mean_ns", {"timed", "table_memory", "wait", "mean_ns"}, true},
        {"overlap_hidden_fraction", {"timed", "overlap", "hidden_fraction"}, true},
        {"dram_latency_mean_ns", {"timed", "dram", "latency", "mean_ns"}, true},
        {"dram_data_bus_utilisation", {"timed", "dram", "controller", "data_bus_utilisation"}, true},
        {"dram_row_hit_rate", {"timed", "dram", "controller", "row_hit_rate"}, true},
        // Energy (docs/ENERGY.md): per ray by component (plot_sweep.py --energy stacks them).
        {"energy_per_ray_pj", {"energy", "per_ray_pj", "total"}, false},
        {"energy_on_chip_per_ray_pj", {"energy", "per_ray_pj", "on_chip"}, false},
        {"energy_core_per_ray_pj", {"energy", "per_ray_pj", "core"}, false},
        {"energy_grug_unit_per_ray_pj", {"energy", "per_ray_pj", "grug_unit"}, false},
        {"energy_table_memory_per_ray_pj", {"energy", "per_ray_pj", "table_memory"}, false},
        {"energy_done_buffer_per_ray_pj", {"energy", "per_ray_pj", "done_buffer"}, false},
        {"energy_cache_per_ray_pj", {"energy", "per_ray_pj", "cache"}, false},
        {"energy_dram_per_ray_pj", {"energy", "per_ray_pj", "dram"}, false},
        {"mrays_per_joule", {"energy", "mrays_per_joule"}, false},
        {"average_power_mw", {"energy", "average_power_mw", "total"}, true},
        {"area_mm2", {"area", "total_mm2"}, false},
    };
    return c;
}

// A stats.json leaf as CSV text; "" when absent. nlohmann prints numbers in
// shortest round-trip form, so the text depends only on the value.
std::string at(const nlohmann::json& j, const std::vector<const char*>& path)
{
    const nlohmann::json* p = &j;
    for (const char* k : path) {
        if (!p->is_object() || !p->contains(k)) return "";
        p = &(*p)[k];
    }
    return p->is_string() ? p->get<std::string>() : p->dump();
}

void writeResults(const SweepSpec& spec, const std::vector<SweepPoint>& points, const fs::path& dir)
{
    std::vector<nlohmann::json> stats(points.size());
    std::set<std::string> schemes;
    bool timed = false;
    for (size_t i = 0; i < points.size(); ++i) {
        const fs::path f = dir / "points" / points[i].id / "stats.json";
        std::ifstream in(f);
        if (!in) continue;
        try {
            stats[i] = nlohmann::json::parse(in);
        } catch (const std::exception&) {
            continue;
        }
        if (stats[i].contains("schemes"))
            for (const auto& [name, s] : stats[i]["schemes"].items()) {
                schemes.insert(name);
                timed = timed || s.contains("timed");
            }
    }
    std::ostringstream csv;
    csv << "id,status";
    for (const SweepAxis& a : spec.axes) csv << "," << csvField(a.key);
    for (const auto& s : schemes)
        for (const Column& c : schemeColumns())
            if (!c.timed || timed) csv << "," << s << "." << c.name;
    csv << ",grug_total_mb,hash_table_mb\n";
    for (size_t i = 0; i < points.size(); ++i) {
        const bool ok = !stats[i].is_null();
        const bool failed = fs::exists(dir / "points" / (points[i].id + ".failed"));
        csv << points[i].id << "," << (ok ? "ok" : failed ? "failed" : "missing");
        for (const auto& v : points[i].axisDisplay) csv << "," << csvField(v);
        for (const auto& s : schemes)
            for (const Column& c : schemeColumns()) {
                if (c.timed && !timed) continue;
                csv << ",";
                if (ok && stats[i]["schemes"].contains(s)) csv << csvField(at(stats[i]["schemes"][s], c.path));
            }
        csv << "," << (ok ? at(stats[i], {"memory_mb", "grug_total_mb"}) : "") << ","
            << (ok ? at(stats[i], {"memory_mb", "hash_table_mb"}) : "") << "\n";
    }
    writeFileAtomic((dir / "results.csv").string(), csv.str());
}

std::string fmtSeconds(double s) { return Progress::duration(s); }

// Seconds between the sweep's progress lines when stderr is not a terminal.
constexpr double kSweepLogIntervalS = 10.0;

// --- One point: the code path every backend runs a point through ------------

// A point is finished when its folder holds a stats.json that parses (folders are
// renamed into place complete; one damaged afterwards is run again, not reported
// as "missing" forever).
bool pointFinished(const fs::path& pointsDir, const std::string& id)
{
    const fs::path f = pointsDir / id / "stats.json";
    std::error_code ec;
    if (!fs::exists(f, ec)) return false;
    std::ifstream in(f, std::ios::binary);
    return nlohmann::json::accept(in);
}

// This executable by a path that works from any cwd (the point runs, the batch script).
std::string selfPath(const std::string& fallback)
{
    std::error_code ec;
    std::string self = fs::read_symlink("/proc/self/exe", ec).string();
    if (ec || self.empty()) self = fs::absolute(fallback).string();
    return self;
}

// A killed sweep leaves half-written point folders behind; their runs are gone
// (children die with the process that started them), so they are only garbage.
// Only called when no run can be writing into DIR (no live Slurm array either).
void removeStaleTemps(const fs::path& pointsDir)
{
    for (const auto& e : fs::directory_iterator(pointsDir))
        if (e.path().filename().string().find(".tmp.") != std::string::npos) fs::remove_all(e.path());
}

// Points whose memory image no finished point has cached yet come in two
// waves: one point per distinct image first, so no two processes build the
// same image at once, then everything else, which loads it.
std::pair<std::vector<size_t>, std::vector<size_t>> imageWaves(const std::vector<SweepPoint>& points,
                                                               const std::vector<size_t>& pending)
{
    std::vector<bool> isPending(points.size(), false);
    for (size_t i : pending) isPending[i] = true;
    std::set<std::string> leaders; // build keys whose image a finished point already cached
    for (size_t i = 0; i < points.size(); ++i)
        if (!isPending[i]) leaders.insert(points[i].buildKey);
    std::vector<size_t> first, rest;
    for (size_t i : pending) (leaders.insert(points[i].buildKey).second ? first : rest).push_back(i);
    return {first, rest};
}

struct PointRun {
    size_t point = 0;
    fs::path tmp; // DIR/points/<id>.tmp.<pid of the process that started the run>
    pid_t pid = -1;
};

// Starts `grugsim run` for one point in its temp folder: stdout discarded,
// stderr kept in the folder for the failure record. The run dies with the
// process that started it (kill -9 included), so a resumed sweep never races a
// leftover run for the same point folder.
PointRun startPoint(const std::string& self, const SweepSpec& spec, const std::vector<SweepPoint>& points, size_t i,
                    const fs::path& pointsDir, const fs::path& cacheDir)
{
    const SweepPoint& p = points[i];
    const pid_t parent = getpid();
    PointRun r;
    r.point = i;
    r.tmp = pointsDir / (p.id + ".tmp." + std::to_string(parent));
    fs::remove(pointsDir / (p.id + ".failed"));
    fs::remove_all(r.tmp);
    fs::create_directories(r.tmp);
    std::vector<std::string> args = {self, "run", "--config", spec.baseFile};
    for (const auto& [k, v] : p.overrides) {
        args.push_back("--set");
        args.push_back(k + "=" + v);
    }
    for (const std::string& a :
         {std::string("--out"), r.tmp.string(), std::string("-q"), std::string("--cache-dir"), cacheDir.string()})
        args.push_back(a);
    const std::string errFile = (r.tmp / "stderr.txt").string();
    std::fflush(nullptr);
    const pid_t pid = fork();
    if (pid < 0) throw std::runtime_error(std::string("sweep: fork failed: ") + std::strerror(errno));
    if (pid == 0) {
        prctl(PR_SET_PDEATHSIG, SIGKILL);
        if (getppid() != parent) _exit(127);
        const int devnull = open("/dev/null", O_WRONLY);
        const int err = open(errFile.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (devnull >= 0) dup2(devnull, 1);
        if (err >= 0) dup2(err, 2);
        std::vector<char*> argv;
        for (auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
        argv.push_back(nullptr);
        execv(self.c_str(), argv.data());
        // stderr is the point's stderr.txt here: the .failed record then says why.
        std::fprintf(stderr, "cannot run %s: %s\n", self.c_str(), std::strerror(errno));
        _exit(127);
    }
    r.pid = pid;
    return r;
}

int exitCodeOf(int status)
{
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// "how: the last non-blank line of the error text", or "how (no error text)".
std::string withLastLine(const std::string& how, const std::string& text)
{
    std::string last;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);)
        if (l.find_first_not_of(" \t\r") != std::string::npos) last = l;
    return last.empty() ? how + " (no error text)" : how + ": " + last;
}

// Why a point's run failed, in one line: "exit 2: grugsim: error: ..." (the last
// line of its stderr), or the signal that killed it.
std::string failureReason(int status, const std::string& stderrText)
{
    return withLastLine(WIFSIGNALED(status) ? "killed by signal " + std::to_string(WTERMSIG(status)) + " (" +
                                                  std::string(strsignal(WTERMSIG(status))) + ")"
                                            : "exit " + std::to_string(exitCodeOf(status)),
                        stderrText);
}

// Moves a finished run into DIR/points/<id>/ (atomic: the point is either
// absent or complete) or records its failure in DIR/points/<id>.failed.
// Returns whether the point succeeded; `why` says why it failed.
bool finishPoint(const PointRun& r, const SweepPoint& p, int status, const fs::path& pointsDir, std::string* why)
{
    const fs::path final = pointsDir / p.id;
    const int code = exitCodeOf(status);
    if (code == 0 && fs::exists(r.tmp / "stats.json")) {
        fs::remove(r.tmp / "stderr.txt");
        fs::remove_all(final); // a partial folder cannot exist, but a stale empty one might
        fs::rename(r.tmp, final);
        return true;
    }
    const std::string err = tail(r.tmp / "stderr.txt", 4000);
    if (why) *why = code == 0 ? std::string("exit 0 but no stats.json written") : failureReason(status, err);
    nlohmann::json f = {{"id", p.id}, {"exit_code", code}, {"stderr_tail", err}};
    for (const auto& [k, v] : p.overrides) f["overrides"][k] = v;
    writeFileAtomic((pointsDir / (p.id + ".failed")).string(), f.dump(2) + "\n");
    fs::remove_all(r.tmp);
    return false;
}

// The reason a .failed record gives, in failureReason's words.
std::string recordedFailure(const fs::path& failedFile)
{
    try {
        std::ifstream in(failedFile);
        const nlohmann::json f = nlohmann::json::parse(in);
        return withLastLine("exit " + std::to_string(f.value("exit_code", -1)), f.value("stderr_tail", std::string()));
    } catch (const std::exception&) {
        return "no readable failure record";
    }
}

struct Layout {
    fs::path dir, points, cache, slurm;
    explicit Layout(const std::string& out)
        : dir(out), points(dir / "points"), cache(dir / "cache"), slurm(dir / "slurm")
    {
    }
};

// The points without a finished result, in expansion order.
std::vector<size_t> pendingPoints(const std::vector<SweepPoint>& points, const fs::path& pointsDir)
{
    std::vector<size_t> pending;
    for (size_t i = 0; i < points.size(); ++i)
        if (!pointFinished(pointsDir, points[i].id)) pending.push_back(i);
    return pending;
}

// --- External commands (sbatch, squeue) ---------------------------------------

bool onPath(const std::string& name)
{
    const char* path = std::getenv("PATH");
    std::stringstream ss(path ? path : "");
    std::string d;
    while (std::getline(ss, d, ':')) {
        const fs::path f = fs::path(d.empty() ? "." : d) / name;
        std::error_code ec;
        if (fs::is_regular_file(f, ec) && access(f.c_str(), X_OK) == 0) return true;
    }
    return false;
}

struct Captured {
    int code = 0;
    std::string out, err;
};

// Runs a command found on PATH and returns its exit code, stdout and stderr.
Captured capture(const std::vector<std::string>& args)
{
    int o[2], e[2];
    if (pipe(o) != 0) throw std::runtime_error(std::string("sweep: pipe failed: ") + std::strerror(errno));
    if (pipe(e) != 0) {
        close(o[0]);
        close(o[1]);
        throw std::runtime_error(std::string("sweep: pipe failed: ") + std::strerror(errno));
    }
    std::fflush(nullptr);
    const pid_t parent = getpid();
    const pid_t pid = fork();
    if (pid < 0) {
        const int err = errno;
        for (int fd : {o[0], o[1], e[0], e[1]}) close(fd);
        throw std::runtime_error(std::string("sweep: fork failed: ") + std::strerror(err));
    }
    if (pid == 0) {
        prctl(PR_SET_PDEATHSIG, SIGKILL);
        if (getppid() != parent) _exit(127);
        dup2(o[1], 1);
        dup2(e[1], 2);
        close(o[0]);
        close(o[1]);
        close(e[0]);
        close(e[1]);
        std::vector<char*> argv;
        for (auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
        argv.push_back(nullptr);
        execvp(argv[0], argv.data());
        std::fprintf(stderr, "cannot run %s: %s\n", argv[0], std::strerror(errno));
        _exit(127);
    }
    close(o[1]);
    close(e[1]);
    Captured c;
    pollfd fds[2] = {{o[0], POLLIN, 0}, {e[0], POLLIN, 0}};
    std::string* sinks[2] = {&c.out, &c.err};
    int nOpen = 2;
    while (nOpen > 0) {
        if (poll(fds, 2, -1) < 0) {
            if (errno == EINTR) continue;
            break;
        }
        for (int k = 0; k < 2; ++k) {
            if (fds[k].fd < 0 || !(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
            char buf[4096];
            const ssize_t n = read(fds[k].fd, buf, sizeof buf);
            if (n > 0) {
                sinks[k]->append(buf, size_t(n));
            } else if (n == 0 || errno != EINTR) {
                close(fds[k].fd);
                fds[k].fd = -1;
                --nOpen;
            }
        }
    }
    for (auto& f : fds)
        if (f.fd >= 0) close(f.fd);
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    c.code = exitCodeOf(status);
    return c;
}

std::string trim(std::string s)
{
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
    size_t b = 0;
    while (b < s.size() && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
    return s.substr(b);
}

// Single quotes for a bash script.
std::string shellQuote(const std::string& s)
{
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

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
        const std::string msg = "sweep: cannot ask Slurm about job " + job + " (recorded in " +
                                (L.slurm / "job").string() + "): " + why;
        if (strict) throw std::runtime_error(msg);
        throw InputError(msg + advice);
    }
    return s == JobState::Active ? job : "";
}

std::string nPoints(size_t n)
{
    return std::to_string(n) + (n == 1 ? " point" : " points");
}

// --- Backends -------------------------------------------------------------------

struct Tally {
    size_t done = 0, failed = 0, total = 0;
};

Tally tally(const std::vector<SweepPoint>& points, const fs::path& pointsDir)
{
    Tally t;
    t.total = points.size();
    for (const SweepPoint& p : points) {
        if (pointFinished(pointsDir, p.id)) ++t.done;
        else if (fs::exists(pointsDir / (p.id + ".failed"))) ++t.failed;
    }
    return t;
}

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
        std::fprintf(stderr, "%ssweep: %zu done, %zu failed, %zu total, ETA %s%s", tty ? "\r" : "", done, failed,
                     total, eta.c_str(), tty ? "   " : "\n");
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
            if (pointFinished(L.points, p.id)) ++done;
            else if (fs::exists(L.points / (p.id + ".failed"))) ++failed;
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

int slurmSweep(const SweepOptions& opt, const SweepSpec& spec, const std::vector<SweepPoint>& points, const Layout& L)
{
    fs::create_directories(L.slurm / "logs");
    const fs::path jobFile = L.slurm / "job", listFile = L.slurm / "points.txt";
    std::set<std::string> ids; // every point this invocation waited for
    // Waits for a job array, then gives a shared filesystem (NFS attribute caches) a
    // moment to show the last renames of points neither finished nor failed.
    auto waitFor = [&](const std::string& job, const std::set<std::string>& jobIds) {
        waitForSlurmJob(opt, job, points, jobIds, L);
        auto unaccounted = [&] {
            size_t n = 0;
            for (const SweepPoint& p : points)
                n += jobIds.count(p.id) && !pointFinished(L.points, p.id) && !fs::exists(L.points / (p.id + ".failed"));
            return n;
        };
        for (int k = 0; k < 10 && unaccounted() > 0; ++k) std::this_thread::sleep_for(std::chrono::seconds(1));
    };
    std::set<std::string> waitedFailed; // failed in a job waited for here: not resubmitted by this invocation
    if (const std::string job = liveSlurmJob(L, true); !job.empty()) {
        // An earlier submission (a crashed, killed or --no-wait runner) is still
        // queued or running: wait for it instead of submitting its points twice.
        std::set<std::string> earlier;
        std::ifstream f(listFile);
        for (std::string id; std::getline(f, id);)
            if (!trim(id).empty()) earlier.insert(trim(id));
        std::printf("sweep: Slurm job %s from an earlier submission is still queued or running (%s); %s\n",
                    job.c_str(), nPoints(earlier.size()).c_str(), opt.noWait ? "not waiting" : "waiting for it");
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
        const std::string self = selfPath(opt.self);
        const std::string script =
            "#!/bin/bash\n"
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
        const fs::path scriptFile = L.slurm / "sweep.sbatch";
        writeFileAtomic(scriptFile.string(), script);

        std::string array = "--array=0-" + std::to_string(to - from - 1);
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
    const Tally t = tally(points, L.points);
    const size_t missing = t.total - t.done - t.failed;
    for (const SweepPoint& p : points)
        if (ids.count(p.id) && !pointFinished(L.points, p.id) && fs::exists(L.points / (p.id + ".failed")))
            std::fprintf(stderr, "sweep: point %s failed (%s); see %s\n", p.id.c_str(),
                         recordedFailure(L.points / (p.id + ".failed")).c_str(), (L.points / (p.id + ".failed")).c_str());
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

int sweepCommand(const SweepOptions& opt)
{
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
        throw InputError("sweep: --out " + opt.outDir + ": '%' in the folder name would be expanded by Slurm in the "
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
