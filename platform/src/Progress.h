// A progress bar on stderr for long runs: rays done, rate, ETA. Silent when stderr
// is not a terminal or when asked to be quiet; cheap to poll (it looks at the
// clock only every 4096 ticks and redraws at most five times a second).
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace grug {

class Progress {
public:
    Progress(uint64_t total, const std::string& label, bool quiet);
    ~Progress();
    void tick(uint64_t n = 1)
    {
        m_done += n;
        if (m_enabled && (m_done & 4095) == 0) maybeDraw();
    }
    void set(uint64_t done)
    {
        m_done = done;
        if (m_enabled) maybeDraw();
    }
    void finish();

private:
    void maybeDraw();
    uint64_t m_total, m_done = 0;
    std::string m_label;
    bool m_enabled;
    bool m_drawn = false;
    std::chrono::steady_clock::time_point m_start, m_last;
};

} // namespace grug
