// The LT booking calendar: gaps are filled by earlier requests booked later.
#include <gtest/gtest.h>

#include "Calendar.h"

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
