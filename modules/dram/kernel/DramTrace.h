// DRAM request traces in DRAMsim3's format, one request per line:
//   0x<hex byte address> READ|WRITE <cycle>
// where cycle is the earliest DRAM clock cycle at which the request may enter.
//
// The recorder writes one line per burst (a request spanning bursts writes each of
// them, consecutive addresses at one cycle), at the request's arrival at the DRAM,
// rounded up to the next DRAM clock edge (where the controller would first see it).
// Loosely-timed runs book out of time order, so lines are sorted by cycle (stable:
// a request's bursts stay together) before they are written. The trace keeps to a
// time window and a size bound; past the bound it stops at a cycle, so what is
// written is every burst that arrived before that cycle. No SystemC.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "DramConfig.h"

namespace grug {

struct DramTraceLine {
    uint64_t addr = 0;
    uint64_t cycle = 0;
    bool write = false;
    uint64_t line = 0; // in the file, from 1 (for messages)
};

class DramTraceRecorder {
public:
    // Arrivals in [beginPs, endPs) are recorded; maxBytes bounds the text.
    DramTraceRecorder(const DramConfig& cfg, uint64_t beginPs, uint64_t endPs, uint64_t maxBytes);

    void record(uint64_t addr, uint32_t bytes, uint64_t arrivalPs);
    // The trace text, sorted by cycle, and the lines (from 1) that start a request
    // although the joining rule (joinsPrevious) would put them in the one before:
    // with them a replay rebuilds every request exactly.
    struct Output {
        std::string text;
        std::vector<uint64_t> splitLines;
    };
    Output output() const;
    std::string text() const { return output().text; }

    uint64_t lines() const; // in text()
    bool truncated() const { return m_cutCycle != kNoCut; }
    uint64_t cutCycle() const { return m_cutCycle; } // first cycle left out (truncated only)
    uint32_t maxRequestBytes() const { return m_maxRequestBytes; }
    // Mean time from a request's arrival to the clock edge its cycle names: what a
    // replay, which can only start a request on an edge, leaves out of each latency.
    double arrivalOffsetMeanPs() const { return m_requests ? double(m_offsetSumPs) / double(m_requests) : 0.0; }
    uint64_t clockPs() const { return m_tck; }

private:
    static constexpr uint64_t kNoCut = ~uint64_t(0);
    struct Rec {
        uint64_t cycle, seq, addr, request;
    };
    uint64_t m_tck, m_burstBytes, m_beginPs, m_endPs, m_maxBytes;
    uint64_t m_bytes = 0;
    uint64_t m_cutCycle = kNoCut;
    uint32_t m_maxRequestBytes = 0;
    uint64_t m_requests = 0, m_offsetSumPs = 0;
    std::vector<Rec> m_recs;
};

// The joining rule of a replay: a line continues the request before it when it is at
// the same cycle, reads the next burst, and the request spans fewer than maxBursts.
bool joinsPrevious(const DramTraceLine& prev, const DramTraceLine& line, uint64_t burstBytes, uint64_t burstsSoFar,
                   uint64_t maxBursts);
// The most bursts a request of up to maxRequestBytes can span, wherever it starts.
uint64_t maxBurstsOf(uint32_t maxRequestBytes, uint64_t burstBytes);

// Parses a trace; InputError "path:line: ..." for a malformed line. WRITE lines are
// refused (the model has no write path): the error names the first one.
std::vector<DramTraceLine> parseDramTrace(const std::string& text, const std::string& path);
std::vector<DramTraceLine> readDramTrace(const std::string& path);

} // namespace grug
