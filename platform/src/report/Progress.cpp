#include "Progress.h"

#include <algorithm>

#include <unistd.h>

#include "Report.h"

namespace grug {

Progress::Progress(uint64_t total, const std::string& label, bool quiet, double intervalSeconds)
    : Progress(total, label, quiet, intervalSeconds, ::isatty(2) == 1, stderr)
{
}

Progress::Progress(uint64_t total, const std::string& label, bool quiet, double intervalSeconds, bool terminal,
                   std::FILE* out)
    : m_total(total), m_label(label), m_terminal(terminal), m_enabled(!quiet && (terminal || intervalSeconds > 0.0)),
      m_interval(intervalSeconds), m_out(out), m_start(std::chrono::steady_clock::now()), m_last(m_start)
{
}

Progress::~Progress()
{
    finish();
}

std::string Progress::duration(double s)
{
    char b[32];
    if (!(s >= 0.0)) s = 0.0;
    if (s >= 3600)
        std::snprintf(b, sizeof b, "%dh%02dm", int(s / 3600), int(s / 60) % 60);
    else if (s >= 60)
        std::snprintf(b, sizeof b, "%dm%02ds", int(s / 60), int(s) % 60);
    else
        std::snprintf(b, sizeof b, "%ds", int(s));
    return b;
}

std::string Progress::line(const std::string& label, uint64_t done, uint64_t total, double seconds)
{
    total = std::max(total, done);
    const double rate = seconds > 0 ? double(done) / seconds : 0.0;
    const double pct = total ? 100.0 * double(done) / double(total) : 100.0;
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s: %llu/%llu rays (%.1f%%), %s, ", label.c_str(), (unsigned long long)done,
                  (unsigned long long)total, pct, rate > 0 ? rateText(rate).c_str() : "- rays/s");
    std::string s = buf;
    if (done >= total) return s + "done in " + duration(seconds);
    return s + "ETA " + (rate > 0 ? duration(double(total - done) / rate) : std::string("?"));
}

void Progress::drawBar(uint64_t total, double secs)
{
    const double rate = secs > 0 ? double(m_done) / secs : 0.0;
    const double frac = total ? std::min(1.0, double(m_done) / double(total)) : 1.0;
    const double eta = rate > 0 ? double(total - std::min(m_done, total)) / rate : 0.0;
    char bar[31];
    const int fill = int(frac * 30.0);
    for (int i = 0; i < 30; ++i) bar[i] = i < fill ? '=' : (i == fill ? '>' : ' ');
    bar[30] = '\0';
    std::fprintf(m_out, "\r%s [%s] %5.1f%% %llu/%llu rays  %.3g rays/s  ETA %.0fs ", m_label.c_str(), bar, 100.0 * frac,
                 (unsigned long long)m_done, (unsigned long long)total, rate, eta);
}

void Progress::maybeDraw()
{
    const auto now = std::chrono::steady_clock::now();
    const uint64_t all = total();
    const double sinceLast = std::chrono::duration<double>(now - m_last).count();
    if (m_terminal ? (sinceLast < 0.2 && m_done < all) : sinceLast < m_interval) return;
    m_last = now;
    const double secs = std::chrono::duration<double>(now - m_start).count();
    if (m_terminal)
        drawBar(all, secs);
    else
        std::fprintf(m_out, "%s\n", line(m_label, m_done, all, secs).c_str());
    std::fflush(m_out);
    m_drawn = true;
}

void Progress::finish()
{
    if (!m_drawn) return;
    m_drawn = false;
    if (m_terminal) {
        std::fprintf(m_out, "\r\033[K");
    } else {
        const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - m_start).count();
        std::fprintf(m_out, "%s\n", line(m_label, m_done, std::max(m_done, total()), secs).c_str());
    }
    std::fflush(m_out);
}

} // namespace grug
