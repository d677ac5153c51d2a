#include "SweepCommand.h"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "AtomicFile.h"
#include "SweepSpec.h"
#include "geometry/Error.h"

namespace fs = std::filesystem;

namespace grug {

namespace {

struct Job {
    size_t point = 0;
    fs::path tmp;
    pid_t pid = -1;
};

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

std::string fmtSeconds(double s)
{
    char b[32];
    if (s >= 3600) std::snprintf(b, sizeof b, "%dh%02dm", int(s / 3600), int(s / 60) % 60);
    else if (s >= 60) std::snprintf(b, sizeof b, "%dm%02ds", int(s / 60), int(s) % 60);
    else std::snprintf(b, sizeof b, "%ds", int(s));
    return b;
}

} // namespace

int sweepCommand(const SweepOptions& opt)
{
    const SweepSpec spec = SweepSpec::fromFile(opt.specFile);
    const std::vector<SweepPoint> points = spec.expand(); // throws for invalid points: exit 2 before any run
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
    const fs::path dir = opt.outDir;
    const fs::path pointsDir = dir / "points";
    const fs::path cacheDir = dir / "cache";
    fs::create_directories(pointsDir);
    fs::create_directories(cacheDir);
    // A killed sweep leaves half-written point folders behind; their runs are
    // gone (children die with the sweep), so they are only garbage.
    for (const auto& e : fs::directory_iterator(pointsDir))
        if (e.path().filename().string().find(".tmp.") != std::string::npos) fs::remove_all(e.path());

    // The child runs need a path that works from any cwd.
    std::error_code ec;
    std::string self = fs::read_symlink("/proc/self/exe", ec).string();
    if (ec || self.empty()) self = fs::absolute(opt.self).string();

    std::vector<size_t> pending;
    size_t done = 0, failed = 0;
    std::set<std::string> builtKeys; // build keys whose image a finished point already cached
    for (size_t i = 0; i < points.size(); ++i) {
        if (fs::exists(pointsDir / points[i].id / "stats.json")) {
            ++done;
            builtKeys.insert(points[i].buildKey);
        } else {
            pending.push_back(i);
        }
    }
    if (done) std::printf("sweep: %zu already finished, %zu to run\n", done, pending.size());
    std::fflush(stdout);

    // Two waves: one point per distinct image first, so no two processes build
    // the same memory image at once; then everything else, which loads it.
    std::vector<size_t> first, rest;
    {
        std::set<std::string> leaders = builtKeys;
        for (size_t i : pending) (leaders.insert(points[i].buildKey).second ? first : rest).push_back(i);
    }

    const bool tty = isatty(2) != 0;
    const auto start = std::chrono::steady_clock::now();
    size_t ranNow = 0;
    const size_t total = points.size();
    auto progress = [&] {
        if (!tty) return;
        const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const size_t left = total - done - failed;
        std::string eta = ranNow ? fmtSeconds(el / double(ranNow) * double(left) / double(std::max(1, opt.jobs))) : "?";
        std::fprintf(stderr, "\rsweep: %zu done, %zu failed, %zu total, ETA %s   ", done, failed, total, eta.c_str());
        std::fflush(stderr);
    };

    const int jobs = std::max(1, opt.jobs);
    std::map<pid_t, Job> running;
    const pid_t parent = getpid();

    auto launch = [&](size_t i) {
        const SweepPoint& p = points[i];
        Job j;
        j.point = i;
        j.tmp = pointsDir / (p.id + ".tmp." + std::to_string(parent));
        fs::remove(pointsDir / (p.id + ".failed"));
        fs::create_directories(j.tmp);
        std::vector<std::string> args = {self, "run", "--config", spec.baseFile};
        for (const auto& [k, v] : p.overrides) {
            args.push_back("--set");
            args.push_back(k + "=" + v);
        }
        for (const std::string& a : {std::string("--out"), j.tmp.string(), std::string("-q"), std::string("--cache-dir"),
                                     cacheDir.string()})
            args.push_back(a);
        const std::string errFile = (j.tmp / "stderr.txt").string();
        std::fflush(nullptr);
        const pid_t pid = fork();
        if (pid < 0) throw std::runtime_error(std::string("sweep: fork failed: ") + std::strerror(errno));
        if (pid == 0) {
            // The run dies with the sweep (kill -9 included), so a resumed sweep
            // never races a leftover run for the same point folder.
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
            _exit(127);
        }
        j.pid = pid;
        running[pid] = j;
    };

    auto reap = [&] {
        int status = 0;
        const pid_t pid = waitpid(-1, &status, 0);
        if (pid < 0) return;
        auto it = running.find(pid);
        if (it == running.end()) return;
        const Job j = it->second;
        running.erase(it);
        ++ranNow;
        const SweepPoint& p = points[j.point];
        const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        const fs::path final = pointsDir / p.id;
        if (code == 0 && fs::exists(j.tmp / "stats.json")) {
            fs::remove(j.tmp / "stderr.txt");
            fs::remove_all(final); // a partial folder cannot exist, but a stale empty one might
            fs::rename(j.tmp, final); // atomic: the point is either absent or complete
            ++done;
        } else {
            nlohmann::json f = {{"id", p.id}, {"exit_code", code}, {"stderr_tail", tail(j.tmp / "stderr.txt", 4000)}};
            for (const auto& [k, v] : p.overrides) f["overrides"][k] = v;
            writeFileAtomic((pointsDir / (p.id + ".failed")).string(), f.dump(2) + "\n");
            fs::remove_all(j.tmp);
            ++failed;
            if (tty) std::fprintf(stderr, "\n");
            std::fprintf(stderr, "sweep: point %s failed (exit %d)\n", p.id.c_str(), code);
        }
        progress();
    };

    progress();
    for (const std::vector<size_t>* wave : {&first, &rest}) {
        for (size_t i : *wave) {
            while (int(running.size()) >= jobs) reap();
            launch(i);
        }
        while (!running.empty()) reap(); // images of this wave are cached before the next starts
    }
    if (tty) std::fprintf(stderr, "\n");

    writeResults(spec, points, dir);
    std::printf("sweep: %zu done, %zu failed of %zu; results: %s\n", done, failed, total, (dir / "results.csv").c_str());
    return failed ? 1 : 0;
}

} // namespace grug
