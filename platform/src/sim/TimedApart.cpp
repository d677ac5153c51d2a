// Timed runs of several schemes, each alone in a child process (see TimedRun.h).
#include "TimedRun.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include "geometry/Error.h"

namespace grug {

namespace {

// A byte stream of plain values, vectors of them and strings (the child's results).
class Bytes {
public:
    template <class T> void put(const T& v)
    {
        static_assert(std::is_trivially_copyable<T>::value, "plain values only");
        const char* p = reinterpret_cast<const char*>(&v);
        m_s.append(p, sizeof v);
    }
    template <class T> void putVec(const std::vector<T>& v)
    {
        static_assert(std::is_trivially_copyable<T>::value, "plain values only");
        put(uint64_t(v.size()));
        m_s.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
    }
    void putStr(const std::string& s)
    {
        put(uint64_t(s.size()));
        m_s += s;
    }
    template <class T> T get()
    {
        T v;
        take(&v, sizeof v);
        return v;
    }
    template <class T> std::vector<T> getVec()
    {
        std::vector<T> v(get<uint64_t>());
        take(v.data(), v.size() * sizeof(T));
        return v;
    }
    std::string getStr()
    {
        std::string s(get<uint64_t>(), '\0');
        take(&s[0], s.size());
        return s;
    }
    std::string& data() { return m_s; }

private:
    void take(void* out, size_t n)
    {
        GRUG_CHECK(m_at + n <= m_s.size(), "a scheme's results were cut short");
        if (n) std::memcpy(out, m_s.data() + m_at, n);
        m_at += n;
    }
    std::string m_s;
    size_t m_at = 0;
};

// Every field of a scheme's result; the reader below takes them in the same order.
void putResult(Bytes& b, const TimedSchemeResult& r, double wall)
{
    const SchemeStats& s = r.functional;
    b.put(s.scheme);
    b.put(s.rays);
    b.put(s.validRays);
    b.put(s.hits);
    b.put(s.reads);
    b.put(s.bytes);
    b.put(s.ops);
    b.putVec(s.traversalReadsPerRay);
    b.putVec(s.readsPerRay);
    b.put(s.byType);
    b.putVec(r.jobs);
    b.putVec(r.hits);
    b.putVec(r.cyclesPerRay);
    b.putStr(stats::toJson(r.report).dump()); // numbers in shortest round-trip form: parsed back bit for bit
    b.put(wall);
}

TimedSchemeResult getResult(Bytes& b, double* wall)
{
    TimedSchemeResult r;
    SchemeStats& s = r.functional;
    s.scheme = b.get<Scheme>();
    s.rays = b.get<uint64_t>();
    s.validRays = b.get<uint64_t>();
    s.hits = b.get<uint64_t>();
    s.reads = b.get<decltype(s.reads)>();
    s.bytes = b.get<decltype(s.bytes)>();
    s.ops = b.get<OpCounts>();
    s.traversalReadsPerRay = b.getVec<uint32_t>();
    s.readsPerRay = b.getVec<uint32_t>();
    for (uint32_t v : s.traversalReadsPerRay) s.traversalReadsHist.add(v); // the distributions (Report.cpp)
    for (uint32_t v : s.readsPerRay) s.readsHist.add(v);
    s.byType = b.get<decltype(s.byType)>();
    r.jobs = b.getVec<RayJob>();
    r.hits = b.getVec<Hit>();
    r.cyclesPerRay = b.getVec<uint32_t>();
    r.report = stats::fromJson<TimedReport>(nlohmann::json::parse(b.getStr()), "timed");
    *wall = b.get<double>();
    s.wallSeconds = *wall;
    return r;
}

void writeAll(int fd, const std::string& s)
{
    for (size_t at = 0; at < s.size();) {
        const ssize_t n = ::write(fd, s.data() + at, s.size() - at);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) _exit(71);
        at += size_t(n);
    }
}

// The child: one scheme's simulation; its result (or its error: 'E', exit code,
// message) down the pipe. It never returns.
[[noreturn]] void runChild(int fd, const MemoryImage& img, Scheme scheme, const std::vector<RayJob>& jobs,
                           const SecondaryRays* secondary, const TimedSpec& spec)
{
    Bytes b;
    try {
        double wall = 0;
        auto results = runTimed(img, {scheme}, jobs, secondary, spec, &wall);
        b.put('R');
        putResult(b, results.at(0), wall);
    } catch (const InputError& e) {
        b = Bytes();
        b.put('E');
        b.put(int32_t(2));
        b.putStr(e.what());
    } catch (const std::exception& e) {
        b = Bytes();
        b.put('E');
        b.put(int32_t(dynamic_cast<const std::logic_error*>(&e) ? 70 : 2));
        b.putStr(e.what());
    }
    writeAll(fd, b.data());
    ::close(fd);
    std::fflush(nullptr);
    _exit(0);
}

// The parent's side: everything the child wrote, then its exit status.
std::string readChild(int fd, pid_t pid, int* status)
{
    std::string data;
    char buf[1 << 16];
    for (;;) {
        const ssize_t n = ::read(fd, buf, sizeof buf);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break;
        data.append(buf, size_t(n));
    }
    ::close(fd);
    while (::waitpid(pid, status, 0) < 0 && errno == EINTR) {
    }
    return data;
}

struct Child {
    pid_t pid = -1;
    int fd = -1;
    Scheme scheme{};
};

Child startChild(const MemoryImage& img, Scheme scheme, const std::vector<RayJob>& jobs,
                 const SecondaryRays* secondary, const TimedSpec& spec)
{
    int fds[2];
    if (::pipe(fds) != 0) throw std::runtime_error(std::string("pipe failed: ") + std::strerror(errno));
    std::fflush(nullptr); // nothing buffered is written twice
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid < 0) {
        const int err = errno;
        ::close(fds[0]);
        ::close(fds[1]);
        throw std::runtime_error(std::string("fork failed: ") + std::strerror(err));
    }
    if (pid == 0) {
        ::close(fds[0]);
        ::prctl(PR_SET_PDEATHSIG, SIGKILL);
        if (::getppid() != parent) _exit(72);
        runChild(fds[1], img, scheme, jobs, secondary, spec);
    }
    ::close(fds[1]);
    return Child{pid, fds[0], scheme};
}

// Everything the child wrote, then its result (or its error, rethrown).
TimedSchemeResult finishChild(const Child& c, double* wall)
{
    int status = 0;
    Bytes b;
    b.data() = readChild(c.fd, c.pid, &status);
    const std::string who = std::string("the timed simulation of ") + schemeName(c.scheme);
    GRUG_CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0 && !b.data().empty(),
               who << " ended with " << (WIFSIGNALED(status) ? "signal " : "status ")
                   << (WIFSIGNALED(status) ? WTERMSIG(status) : WEXITSTATUS(status)) << " and no result");
    if (b.get<char>() == 'E') {
        const int code = b.get<int32_t>();
        const std::string msg = b.getStr();
        if (code == 2) throw InputError(msg);
        throw std::logic_error(msg);
    }
    return getResult(b, wall);
}

void stopChild(const Child& c)
{
    ::kill(c.pid, SIGKILL);
    ::close(c.fd);
    int status = 0;
    while (::waitpid(c.pid, &status, 0) < 0 && errno == EINTR) {
    }
}

} // namespace

std::vector<TimedSchemeResult> runTimedApart(const MemoryImage& img, const std::vector<Scheme>& schemes,
                                             const std::vector<RayJob>& jobs, const SecondaryRays* secondary,
                                             const TimedSpec& spec, std::vector<double>* wallSeconds, int atOnce)
{
    std::vector<TimedSchemeResult> out;
    if (wallSeconds) wallSeconds->clear();
    const size_t limit = size_t(std::max(1, atOnce));
    std::vector<Child> running; // started, in scheme order
    size_t next = 0;
    auto start = [&] {
        const Scheme s = schemes[next++];
        TimedSpec alone = spec; // a scheme's DRAM trace keeps the name it has beside the others
        if (!spec.dramTracePath.empty()) alone.dramTracePath = dramTracePathFor(spec.dramTracePath, s, schemes.size());
        if (limit > 1) alone.progressLines = true; // two bars would redraw over each other
        running.push_back(startChild(img, s, jobs, secondary, alone));
    };
    try {
        while (next < schemes.size() && running.size() < limit) start();
        while (!running.empty()) {
            const Child c = running.front();
            running.erase(running.begin());
            double wall = 0;
            out.push_back(finishChild(c, &wall)); // reaps c, also when it throws
            if (wallSeconds) wallSeconds->push_back(wall);
            if (next < schemes.size()) start();
        }
    } catch (...) {
        for (const Child& r : running) stopChild(r);
        throw;
    }
    return out;
}

} // namespace grug
