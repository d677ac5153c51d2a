// A bound on the VCD trace's size (trace.vcd_max_mb). SystemC writes the VCD as the
// simulation runs and has no size limit; this watches the file and, once it reaches
// the bound, ends the trace window (g_traceWindow) at the current simulated time:
// traced values then hold still, so the writer adds nothing more. The run itself goes
// on unchanged; the VCD ends at that time and a warning says where.
#pragma once

#include <cstdint>
#include <string>

namespace grug {

class VcdBound {
public:
    VcdBound(std::string path, uint64_t maxBytes) : m_path(std::move(path)), m_maxBytes(maxBytes) {}
    // Called on trace activity (reads, finished rays); looks at the file every
    // kPollEvery calls.
    void poll()
    {
        if (m_stopped || ++m_calls % kPollEvery != 0) return;
        check();
    }
    // Looks at the file now.
    void check();
    bool stopped() const { return m_stopped; }
    uint64_t stoppedAtPs() const { return m_stoppedAtPs; }
    uint64_t maxBytes() const { return m_maxBytes; }
    // The warning of a stopped trace ("" when it was not stopped).
    std::string warning(const std::string& finalPath, double maxMb) const;

private:
    static constexpr uint64_t kPollEvery = 256;
    std::string m_path;
    uint64_t m_maxBytes;
    uint64_t m_calls = 0;
    bool m_stopped = false;
    uint64_t m_stoppedAtPs = 0;
};

} // namespace grug
