#include "Progress.h"

#include <cstdio>

#include <unistd.h>

namespace grug {

Progress::Progress(uint64_t total, const std::string& label, bool quiet)
    : m_total(total), m_label(label), m_enabled(!quiet && ::isatty(2) == 1),
      m_start(std::chrono::steady_clock::now()), m_last(m_start)
{
}

Progress::~Progress() { finish(); }

void Progress::maybeDraw()
{
    const auto now = std::chrono::steady_clock::now();
    if (now - m_last < std::chrono::milliseconds(200) && m_done < m_total) return;
    m_last = now;
    const double secs = std::chrono::duration<double>(now - m_start).count();
    const double rate = secs > 0 ? double(m_done) / secs : 0.0;
    const double frac = m_total ? double(m_done) / double(m_total) : 1.0;
    const double eta = rate > 0 ? double(m_total - std::min(m_done, m_total)) / rate : 0.0;
    char bar[31];
    const int fill = int(frac * 30.0);
    for (int i = 0; i < 30; ++i) bar[i] = i < fill ? '=' : (i == fill ? '>' : ' ');
    bar[30] = '\0';
    std::fprintf(stderr, "\r%s [%s] %5.1f%% %llu/%llu rays  %.3g rays/s  ETA %.0fs ", m_label.c_str(), bar,
                 100.0 * frac, (unsigned long long)m_done, (unsigned long long)m_total, rate, eta);
    std::fflush(stderr);
    m_drawn = true;
}

void Progress::finish()
{
    if (m_drawn) {
        std::fprintf(stderr, "\r\033[K");
        std::fflush(stderr);
        m_drawn = false;
    }
}

} // namespace grug
