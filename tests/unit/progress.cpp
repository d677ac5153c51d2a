// Progress: plain lines at the configured interval when stderr is not a terminal (pipes,
// batch logs), nothing when quiet or at interval 0, the line's words (done/total, rate,
// ETA) and a total that grows while the run goes.
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "Progress.h"

using namespace grug;

namespace {

// What a Progress wrote to a temporary stream, line by line.
struct Sink {
    std::FILE* f = std::tmpfile();
    ~Sink() { std::fclose(f); }
    std::vector<std::string> lines() const
    {
        std::fflush(f);
        std::rewind(f);
        std::vector<std::string> out;
        std::string cur;
        for (int c; (c = std::fgetc(f)) != EOF;) {
            if (c == '\n') {
                out.push_back(cur);
                cur.clear();
            } else {
                cur += char(c);
            }
        }
        if (!cur.empty()) out.push_back(cur);
        return out;
    }
};

void sleepS(double s)
{
    std::this_thread::sleep_for(std::chrono::duration<double>(s));
}

} // namespace

TEST(Progress, ANonTerminalGetsAPlainLineEveryInterval)
{
    Sink out;
    {
        Progress p(3 * 4096, "simulating", false, 0.05, false, out.f);
        p.tick(4096); // before the first interval: nothing
        EXPECT_TRUE(out.lines().empty());
        sleepS(0.08);
        p.tick(4096); // an interval later: a line
        ASSERT_EQ(out.lines().size(), 1u);
        p.tick(4095); // not at a 4096-ray boundary: the clock is not even read
        sleepS(0.08);
        p.tick(1);
    } // the destructor prints the last line
    const std::vector<std::string> l = out.lines();
    ASSERT_EQ(l.size(), 3u);
    EXPECT_EQ(l[0].rfind("simulating: 8192/12288 rays (66.7%), ", 0), 0u) << l[0];
    EXPECT_NE(l[0].find("rays/s"), std::string::npos) << l[0];
    EXPECT_NE(l[0].find(", ETA "), std::string::npos) << l[0];
    EXPECT_EQ(l[1].rfind("simulating: 12288/12288 rays (100.0%), ", 0), 0u) << l[1];
    EXPECT_EQ(l[2].rfind("simulating: 12288/12288 rays (100.0%), ", 0), 0u) << l[2];
    EXPECT_NE(l[2].find("done in "), std::string::npos) << l[2];
    for (const std::string& s : l) EXPECT_EQ(s.find('\r'), std::string::npos) << "no terminal control in a log";
}

TEST(Progress, QuietOrIntervalZeroPrintsNothingOnANonTerminal)
{
    for (const auto& [quiet, interval] : {std::pair<bool, double>{true, 0.001}, {false, 0.0}}) {
        Sink out;
        {
            Progress p(1 << 16, "tracing kd", quiet, interval, false, out.f);
            for (int i = 0; i < 16; ++i) {
                sleepS(0.002);
                p.tick(4096);
            }
        }
        EXPECT_TRUE(out.lines().empty()) << "quiet " << quiet << " interval " << interval;
    }
    Sink term; // quiet silences the terminal bar too
    {
        Progress p(1 << 16, "x", true, 10.0, true, term.f);
        p.set(4096);
    }
    EXPECT_TRUE(term.lines().empty());
}

TEST(Progress, ShortRunsPrintNothingAndAGrowingTotalIsRead)
{
    Sink quick;
    {
        Progress p(100, "x", false, 10.0, false, quick.f);
        p.tick(100);
    }
    EXPECT_TRUE(quick.lines().empty()) << "a run shorter than the interval prints no line at all";

    Sink out;
    uint64_t total = 4096;
    {
        Progress p(total, "tracing grug", false, 0.001, false, out.f);
        p.setTotal([&total] { return total; });
        total = 5 * 4096; // secondary rays joined the queue
        sleepS(0.01);
        p.tick(4096);
    }
    const auto l = out.lines();
    ASSERT_FALSE(l.empty());
    EXPECT_EQ(l[0].rfind("tracing grug: 4096/20480 rays (20.0%)", 0), 0u) << l[0];
}

TEST(Progress, LineAndDurationWords)
{
    EXPECT_EQ(Progress::line("simulating", 500, 1000, 2.0), "simulating: 500/1000 rays (50.0%), 250 rays/s, ETA 2s");
    EXPECT_EQ(Progress::line("s", 3000000, 9000000, 1.0), "s: 3000000/9000000 rays (33.3%), 3 Mrays/s, ETA 2s");
    EXPECT_EQ(Progress::line("s", 10, 10, 65.0), "s: 10/10 rays (100.0%), 0.154 rays/s, done in 1m05s");
    EXPECT_EQ(Progress::line("s", 0, 10, 0.0), "s: 0/10 rays (0.0%), - rays/s, ETA ?");
    EXPECT_EQ(Progress::duration(43.9), "43s");
    EXPECT_EQ(Progress::duration(185), "3m05s");
    EXPECT_EQ(Progress::duration(3720), "1h02m");
    EXPECT_EQ(Progress::duration(-1), "0s");
}
