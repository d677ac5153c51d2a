#include "VcdBound.h"

#include <sstream>

#include <sys/stat.h>

#include "Txn.h"

namespace grug {

void VcdBound::check()
{
    if (m_stopped) return;
    struct stat st;
    if (::stat(m_path.c_str(), &st) != 0 || uint64_t(st.st_size) < m_maxBytes) return;
    m_stopped = true;
    m_stoppedAtPs = nowPs();
    if (m_stoppedAtPs < g_traceWindow.endPs) g_traceWindow.endPs = m_stoppedAtPs;
}

std::string VcdBound::warning(const std::string& finalPath, double maxMb) const
{
    if (!m_stopped) return "";
    std::ostringstream w;
    w << "trace.vcd " << finalPath << ": stopped at trace.vcd_max_mb = " << maxMb << " at simulated time "
      << double(m_stoppedAtPs) * 1e-3 << " ns; values after it are not traced (the run's results are complete; "
      << "raise trace.vcd_max_mb or narrow trace.time_begin_ns/time_end_ns for a longer trace)";
    return w.str();
}

} // namespace grug
