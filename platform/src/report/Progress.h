// Progress of a long run on stderr: rays done of the total, rate, ETA.
//  - On a terminal: a bar redrawn in place (at most five times a second), erased at
//    the end.
//  - Anywhere else (pipes, batch and Slurm logs): a plain line every intervalSeconds
//    (run.progress_interval_s), "simulating: 40960/65536 rays (62.5%), 3.10 krays/s,
//    ETA 8s", and a last line at the end when any was printed; 0 = no lines.
//  - Nothing at all when quiet (--quiet).
// Cheap to poll: the clock is read only every 4096 ticks. The total may grow while
// the run goes (secondary rays spawn as rays finish), so the ETA is for the rays
// known so far.
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>

namespace grug {

class Progress {
public:
    Progress(uint64_t total, const std::string& label, bool quiet, double intervalSeconds = 10.0);
    // The same, with the stream and whether it is a terminal given (for tests).
    Progress(uint64_t total, const std::string& label, bool quiet, double intervalSeconds, bool terminal,
             std::FILE* out);
    ~Progress();
    Progress(const Progress&) = delete;
    Progress& operator=(const Progress&) = delete;

    // Where the total comes from when it grows during the run (read at each draw).
    void setTotal(std::function<uint64_t()> total) { m_totalFn = std::move(total); }
    void tick(uint64_t n = 1)
    {
        const uint64_t before = m_done;
        m_done += n;
        if (m_enabled && (before >> 12) != (m_done >> 12)) maybeDraw();
    }
    void set(uint64_t done)
    {
        m_done = done;
        if (m_enabled) maybeDraw();
    }
    void finish();

    // The plain line: "label: done/total rays (pct%), rate, ETA eta".
    static std::string line(const std::string& label, uint64_t done, uint64_t total, double seconds);
    // A duration a person reads at a glance: "43s", "3m05s", "1h02m".
    static std::string duration(double seconds);

private:
    void maybeDraw();
    void drawBar(uint64_t total, double seconds);
    uint64_t total() const { return m_totalFn ? m_totalFn() : m_total; }

    uint64_t m_total, m_done = 0;
    std::function<uint64_t()> m_totalFn;
    std::string m_label;
    bool m_terminal;
    bool m_enabled;
    double m_interval;
    std::FILE* m_out;
    bool m_drawn = false; // a bar is on the terminal line, or a plain line was printed
    std::chrono::steady_clock::time_point m_start, m_last;
};

} // namespace grug
