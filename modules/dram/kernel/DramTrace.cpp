// DRAMsim3-format request traces; see DramTrace.h.
#include "DramTrace.h"

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "geometry/Error.h"

namespace grug {

namespace {

uint64_t textBytes(uint64_t addr, uint64_t cycle)
{
    char buf[64];
    return uint64_t(std::snprintf(buf, sizeof buf, "0x%" PRIX64 " READ %" PRIu64 "\n", addr, cycle));
}

[[noreturn]] void badLine(const std::string& path, uint64_t line, const std::string& why)
{
    throw InputError(path + ":" + std::to_string(line) + ": " + why);
}

} // namespace

DramTraceRecorder::DramTraceRecorder(const DramConfig& cfg, uint64_t beginPs, uint64_t endPs, uint64_t maxBytes)
    : m_tck(cfg.clockPs()), m_burstBytes(cfg.burstBytes), m_beginPs(beginPs), m_endPs(endPs), m_maxBytes(maxBytes)
{
}

void DramTraceRecorder::record(uint64_t addr, uint32_t bytes, uint64_t arrivalPs)
{
    if (arrivalPs < m_beginPs || arrivalPs >= m_endPs || bytes == 0) return;
    const uint64_t cycle = (arrivalPs + m_tck - 1) / m_tck;
    if (cycle >= m_cutCycle) return;
    m_maxRequestBytes = std::max(m_maxRequestBytes, bytes);
    ++m_requests;
    m_offsetSumPs += cycle * m_tck - arrivalPs;
    const uint64_t first = addr / m_burstBytes, last = (addr + bytes - 1) / m_burstBytes;
    for (uint64_t b = first; b <= last; ++b) {
        const uint64_t a = b * m_burstBytes;
        m_bytes += textBytes(a, cycle);
        if (m_bytes > m_maxBytes && m_cutCycle == kNoCut) {
            // Stop at this cycle: everything that arrived before it is kept (a
            // loosely-timed booking may still add an earlier arrival, which fits).
            m_cutCycle = cycle;
            return;
        }
        m_recs.push_back({cycle, m_recs.size(), a, m_requests});
    }
}

uint64_t DramTraceRecorder::lines() const
{
    uint64_t n = 0;
    for (const Rec& r : m_recs) n += r.cycle < m_cutCycle;
    return n;
}

bool joinsPrevious(const DramTraceLine& prev, const DramTraceLine& line, uint64_t burstBytes, uint64_t burstsSoFar,
                   uint64_t maxBursts)
{
    return line.cycle == prev.cycle && line.addr % burstBytes == 0 &&
           line.addr / burstBytes == prev.addr / burstBytes + 1 && burstsSoFar < maxBursts;
}

uint64_t maxBurstsOf(uint32_t maxRequestBytes, uint64_t burstBytes)
{
    return maxRequestBytes <= burstBytes ? 1 : (maxRequestBytes + burstBytes - 2) / burstBytes + 1;
}

DramTraceRecorder::Output DramTraceRecorder::output() const
{
    std::vector<Rec> recs = m_recs;
    std::sort(recs.begin(), recs.end(),
              [](const Rec& a, const Rec& b) { return a.cycle != b.cycle ? a.cycle < b.cycle : a.seq < b.seq; });
    Output out;
    out.text.reserve(size_t(std::min<uint64_t>(m_bytes, uint64_t(1) << 32)));
    const uint64_t maxBursts = maxBurstsOf(m_maxRequestBytes, m_burstBytes);
    char buf[64];
    DramTraceLine prev;
    uint64_t bursts = 0;
    for (size_t i = 0; i < recs.size() && recs[i].cycle < m_cutCycle; ++i) {
        const Rec& r = recs[i];
        const int n = std::snprintf(buf, sizeof buf, "0x%" PRIX64 " READ %" PRIu64 "\n", r.addr, r.cycle);
        out.text.append(buf, size_t(n));
        DramTraceLine line;
        line.addr = r.addr;
        line.cycle = r.cycle;
        const bool joins = i > 0 && joinsPrevious(prev, line, m_burstBytes, bursts, maxBursts);
        const bool same = i > 0 && recs[i - 1].request == r.request;
        if (joins && !same) out.splitLines.push_back(i + 1);
        bursts = joins && same ? bursts + 1 : 1;
        prev = line;
    }
    return out;
}

std::vector<DramTraceLine> parseDramTrace(const std::string& text, const std::string& path)
{
    std::vector<DramTraceLine> out;
    std::istringstream in(text);
    std::string raw;
    uint64_t lineNo = 0;
    while (std::getline(in, raw)) {
        ++lineNo;
        const size_t hash = raw.find('#');
        std::istringstream ls(hash == std::string::npos ? raw : raw.substr(0, hash));
        std::string addr, op, cycle, extra;
        if (!(ls >> addr)) continue; // blank or comment
        if (!(ls >> op >> cycle) || (ls >> extra))
            badLine(path, lineNo, "expected '0x<address> READ|WRITE <cycle>' (got '" + raw + "')");
        DramTraceLine l;
        l.line = lineNo;
        char* end = nullptr;
        const bool hex = addr.size() > 2 && addr[0] == '0' && (addr[1] == 'x' || addr[1] == 'X');
        l.addr = std::strtoull(addr.c_str() + (hex ? 2 : 0), &end, hex ? 16 : 10);
        if (addr.empty() || *end != '\0' || addr[0] == '-')
            badLine(path, lineNo, "address is not a number (got '" + addr + "')");
        l.cycle = std::strtoull(cycle.c_str(), &end, 10);
        if (cycle.empty() || *end != '\0' || cycle[0] == '-')
            badLine(path, lineNo, "cycle is not a whole number (got '" + cycle + "')");
        if (op == "WRITE" || op == "write")
            badLine(path, lineNo,
                    "WRITE: the DRAM model has no write path (GrUG's traffic is read-only); "
                    "remove the writes or replay the reads alone");
        if (op != "READ" && op != "read") badLine(path, lineNo, "expected READ or WRITE (got '" + op + "')");
        out.push_back(l);
    }
    return out;
}

std::vector<DramTraceLine> readDramTrace(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path + ": cannot read the DRAM trace");
    std::ostringstream os;
    os << in.rdbuf();
    return parseDramTrace(os.str(), path);
}

} // namespace grug
