#include "RunObserver.h"

#include <cstdio>

#include "AtomicFile.h"

namespace grug {

RunObserver::RunObserver(const std::string& scheme, const TraceWindowSpec& w, Progress* progress)
    : m_scheme(scheme), m_w(w), m_progress(progress)
{
}

namespace {
std::string event(const std::string& name, const std::string& pid, uint32_t tid, uint64_t startPs, uint64_t endPs,
                  const std::string& args)
{
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "{\"name\":\"%s\",\"ph\":\"X\",\"pid\":\"%s\",\"tid\":%u,\"ts\":%.6f,\"dur\":%.6f,\"args\":{%s}}",
                  name.c_str(), pid.c_str(), tid, double(startPs) * 1e-6, double(endPs - startPs) * 1e-6, args.c_str());
    return buf;
}
} // namespace

void RunObserver::memory(uint32_t core, uint32_t slot, uint32_t ray, const MemRequest& r, uint64_t issuePs,
                         uint64_t respPs)
{
    if (m_vcd) m_vcd->poll();
    if (m_w.chromePath.empty() || m_events.size() >= m_limit || !inWindow(ray, issuePs, respPs)) return;
    char args[160];
    std::snprintf(args, sizeof args, "\"ray\":%u,\"addr\":\"0x%llx\",\"bytes\":%u", ray, (unsigned long long)r.addr,
                  r.bytes);
    m_events.push_back(event(regionName(r.region), m_scheme, core * 1000 + slot + 1, issuePs, respPs, args));
}

void RunObserver::dda(uint32_t core, uint32_t ray, uint64_t startPs, uint64_t endPs)
{
    if (m_w.chromePath.empty() || m_events.size() >= m_limit || !inWindow(ray, startPs, endPs)) return;
    m_events.push_back(event("dda", m_scheme, core * 1000, startPs, endPs, "\"ray\":" + std::to_string(ray)));
}

void RunObserver::rayDone(uint32_t core, uint32_t slot, uint32_t ray, uint64_t startPs, uint64_t endPs, bool hit)
{
    if (m_progress) m_progress->tick();
    if (m_vcd) m_vcd->poll();
    if (m_w.chromePath.empty() || m_events.size() >= m_limit || !inWindow(ray, startPs, endPs)) return;
    m_events.push_back(event("ray " + std::to_string(ray), m_scheme, core * 1000 + slot + 1, startPs, endPs,
                             std::string("\"hit\":") + (hit ? "true" : "false")));
}

void RunObserver::writeChromeTrace(const std::string& path, const std::vector<const RunObserver*>& observers,
                                   const std::string& header)
{
    std::string out = "{\"displayTimeUnit\":\"ns\",\"otherData\":" + header + ",\"traceEvents\":[\n";
    bool first = true;
    for (const RunObserver* o : observers)
        for (const std::string& e : o->events()) {
            if (!first) out += ",\n";
            out += e;
            first = false;
        }
    out += "\n]}\n";
    writeFileAtomic(path, out);
}

} // namespace grug
