// The LT booking calendar: gaps are filled by earlier requests booked later.
#include <gtest/gtest.h>

#include "Calendar.h"

#include <vector>

using grug::Calendar;

TEST(Calendar, BooksInOrderLikeBusyUntil)
{
    Calendar c;
    EXPECT_EQ(c.reserve(0, 10), 0u);
    EXPECT_EQ(c.reserve(0, 10), 10u);
    EXPECT_EQ(c.reserve(5, 10), 20u);
    EXPECT_EQ(c.reserve(100, 1), 100u);
}

TEST(Calendar, AnEarlierRequestBookedLaterFillsTheGap)
{
    Calendar c;
    EXPECT_EQ(c.reserve(100, 10), 100u); // a core far ahead books first
    EXPECT_EQ(c.reserve(0, 10), 0u);     // an earlier request is not queued behind it
    EXPECT_EQ(c.reserve(95, 10), 110u);  // the gap before 100 is too short
    EXPECT_EQ(c.reserve(85, 10), 85u);   // this one fits exactly
    EXPECT_EQ(c.reserve(80, 10), 120u);
}

TEST(Calendar, PruneForgetsThePast)
{
    Calendar c;
    for (uint64_t t = 0; t < 1000; t += 20) c.reserve(t, 5);
    EXPECT_EQ(c.intervals(), 50u);
    c.prune(500);
    EXPECT_EQ(c.intervals(), 25u);
    EXPECT_EQ(c.reserve(500, 5), 505u) << "[500, 505) is still booked";
    EXPECT_EQ(c.reserve(500, 20), 985u) << "every later gap is 15 long";
    c.prune(10000);
    EXPECT_EQ(c.intervals(), 0u);
}

namespace {
// A tiny deterministic generator (the tests must not depend on the library's).
struct Lcg {
    uint64_t s;
    uint64_t next(uint64_t n)
    {
        s = s * 6364136223846793005ull + 1442695040888963407ull;
        return (s >> 33) % n;
    }
};
// Random bookings of at least `minimum`, in random order, against a bitmap of busy
// time units; the calendar holds the bitmap's busy runs that end after the prune
// time, runs closer than `minimum` counted as one (the calendar merges such gaps).
void agreesWithBruteForce(uint64_t minimum)
{
    for (uint64_t seed = 1; seed <= 20; ++seed) {
        Lcg r{seed};
        Calendar c(minimum);
        std::vector<bool> busy(4096, false);
        uint64_t floor = 0; // prune time: nothing is asked before it
        for (int i = 0; i < 300; ++i) {
            const uint64_t t = floor + r.next(600), d = minimum + r.next(12);
            uint64_t want = t;
            for (;; ++want) {
                bool free = true;
                for (uint64_t k = want; k < want + d && free; ++k) free = !busy[k];
                if (free) break;
            }
            for (uint64_t k = want; k < want + d; ++k) busy[k] = true;
            // Both ways of booking: reserve(), and earliest() then book() (DramCalendar's).
            if (i % 3 == 0) {
                ASSERT_EQ(c.earliest(t, d), want) << "minimum " << minimum << " seed " << seed << " booking " << i;
                c.book(want, d);
            } else {
                ASSERT_EQ(c.reserve(t, d), want) << "minimum " << minimum << " seed " << seed << " booking " << i;
            }
            size_t runs = 0;
            uint64_t lastEnd = 0;
            bool any = false;
            for (uint64_t k = 0; k < busy.size(); ++k) {
                if (!busy[k] || (k > 0 && busy[k - 1])) continue; // a run starts at k
                uint64_t end = k;
                while (end < busy.size() && busy[end]) ++end;
                const bool merged = any && k - lastEnd < minimum;
                if (!merged && any && lastEnd > floor) ++runs; // the run before is complete
                any = true;
                lastEnd = end;
            }
            if (any && lastEnd > floor) ++runs;
            ASSERT_EQ(c.intervals(), runs) << "minimum " << minimum << " seed " << seed << " booking " << i;
            if (i % 25 == 24) c.prune(floor += r.next(60));
        }
    }
}
} // namespace

TEST(Calendar, AgreesWithABruteForceTimelineInAnyCallOrder)
{
    agreesWithBruteForce(1);
}

TEST(Calendar, GapsShorterThanTheMinimumBookingChangeNoAnswer)
{
    agreesWithBruteForce(3);
    agreesWithBruteForce(7);
    Calendar c(10);
    EXPECT_THROW(c.reserve(0, 5), std::logic_error) << "a booking shorter than the declared minimum";
    EXPECT_EQ(c.reserve(0, 0), 0u) << "an empty booking books nothing";
}
