// The sweep backends' shared parts; see SweepRunner.h.
#include "SweepRunner.h"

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

namespace grug::sweep {

namespace fs = std::filesystem;

std::string tail(const fs::path& p, size_t maxBytes)
{
    std::ifstream f(p, std::ios::binary);
    std::ostringstream ss;
    ss << f.rdbuf();
    const std::string s = ss.str();
    return s.size() > maxBytes ? s.substr(s.size() - maxBytes) : s;
}

std::string fmtSeconds(double s)
{
    return Progress::duration(s);
}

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
    // -j 1: a point's schemes one after the other; the sweep's -j runs points at once.
    for (const std::string& a : {std::string("--out"), r.tmp.string(), std::string("-q"), std::string("-j"),
                                 std::string("1"), std::string("--cache-dir"), cacheDir.string()})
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

std::string nPoints(size_t n)
{
    return std::to_string(n) + (n == 1 ? " point" : " points");
}

Tally tally(const std::vector<SweepPoint>& points, const fs::path& pointsDir)
{
    Tally t;
    t.total = points.size();
    for (const SweepPoint& p : points) {
        if (pointFinished(pointsDir, p.id))
            ++t.done;
        else if (fs::exists(pointsDir / (p.id + ".failed")))
            ++t.failed;
    }
    return t;
}

} // namespace grug::sweep
