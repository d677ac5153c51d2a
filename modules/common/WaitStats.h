// Distribution of waiting times at a shared resource: count, sum, max and a
// log2 histogram (bucket i holds waits in [2^(i-1), 2^i) cycles; bucket 0 = no wait).
#pragma once

#include <array>
#include <cstdint>

#include <vector>

#include "StatsFields.h"

namespace grug {

// stats.json: a wait distribution (request_wait, latency, wait, ...).
struct WaitReport {
    uint64_t count = 0;
    double meanNs = 0, maxNs = 0, totalNs = 0;
    std::vector<uint64_t> histogramLog2Cycles; // trailing empty buckets dropped
    template <class V> void fields(V& v)
    {
        v("count", count);
        v("mean_ns", meanNs);
        v("max_ns", maxNs);
        v("total_ns", totalNs);
        v("histogram_log2_cycles", histogramLog2Cycles);
    }
};

class WaitStats {
public:
    static constexpr int kBuckets = 24;
    void add(uint64_t waitPs, uint64_t periodPs)
    {
        ++m_count;
        m_sumPs += waitPs;
        if (waitPs > m_maxPs) m_maxPs = waitPs;
        if (waitPs == 0) { // the common case: no division, no search
            ++m_hist[0];
            return;
        }
        const uint64_t cycles = periodPs ? waitPs / periodPs : waitPs;
        // The bucket is the cycles' bit width (2^(b-1) <= cycles < 2^b), capped.
        const int width = cycles ? 64 - __builtin_clzll(cycles) : 0;
        ++m_hist[size_t(width < kBuckets - 1 ? width : kBuckets - 1)];
    }
    uint64_t count() const { return m_count; }
    uint64_t sumPs() const { return m_sumPs; }
    double meanPs() const { return m_count ? double(m_sumPs) / double(m_count) : 0.0; }
    WaitReport report() const
    {
        WaitReport r;
        r.histogramLog2Cycles.assign(m_hist.begin(), m_hist.end());
        while (!r.histogramLog2Cycles.empty() && r.histogramLog2Cycles.back() == 0) r.histogramLog2Cycles.pop_back();
        r.count = m_count;
        r.meanNs = meanPs() * 1e-3;
        r.maxNs = double(m_maxPs) * 1e-3;
        r.totalNs = double(m_sumPs) * 1e-3;
        return r;
    }

private:
    uint64_t m_count = 0, m_sumPs = 0, m_maxPs = 0;
    std::array<uint64_t, kBuckets> m_hist{};
};

// Time-weighted occupancy of a queue, overall and per time window.
class Occupancy {
public:
    explicit Occupancy(uint64_t windowPs = 0) : m_windowPs(windowPs) {}
    void change(uint64_t nowPs, int delta)
    {
        advance(nowPs);
        m_level = uint64_t(int64_t(m_level) + delta);
        if (m_level > m_max) m_max = m_level;
    }
    void advance(uint64_t nowPs)
    {
        if (nowPs < m_lastPs) nowPs = m_lastPs; // LT callers may be slightly out of order
        while (m_windowPs && nowPs >= m_windowEndPs()) {
            const uint64_t end = m_windowEndPs();
            m_integral += m_level * (end - m_lastPs);
            m_windowIntegral.push_back(m_integral - m_windowStartIntegral);
            m_windowStartIntegral = m_integral;
            m_lastPs = end;
        }
        m_integral += m_level * (nowPs - m_lastPs);
        m_lastPs = nowPs;
    }
    uint64_t level() const { return m_level; }
    double mean(uint64_t endPs) const { return endPs ? double(m_integral) / double(endPs) : 0.0; }
    uint64_t max() const { return m_max; }
    std::vector<double> windows() const
    {
        std::vector<double> w;
        for (uint64_t v : m_windowIntegral) w.push_back(double(v) / double(m_windowPs));
        return w;
    }

private:
    uint64_t m_windowEndPs() const { return (m_windowIntegral.size() + 1) * m_windowPs; }
    uint64_t m_windowPs = 0;
    uint64_t m_level = 0, m_max = 0, m_lastPs = 0;
    uint64_t m_integral = 0, m_windowStartIntegral = 0;
    std::vector<uint64_t> m_windowIntegral;
};

} // namespace grug
