// The DRAM module in a harness: analytical latencies, served bytes, peak bandwidth.
#include <gtest/gtest.h>

#include "Dram.h"
#include "Harness.h"
#include "SceneFixtures.h"
#include "image/ImageBuilder.h"

using namespace grug;

namespace {
DramConfig simpleDram()
{
    DramConfig c;
    c.channels = 1;
    c.banks = 8;
    c.clockMHz = 1000.0;
    c.tRcd = 12;
    c.tCl = 12;
    c.tRp = 12;
    c.tRas = 28;
    c.tBurst = 4;
    c.refresh = false;
    return c;
}
MemoryImage smallImage()
{
    return buildImage(test::randomSoup(200, 1), ImageBuildParams{});
}
} // namespace

TEST(DramModule, IdleReadTakesExactlyTrcdPlusTclPlusBurst)
{
    const MemoryImage img = smallImage();
    const uint64_t addr = img.base(Region::Triangles);
    Dram dram("dram", simpleDram(), true, img, 1000000);
    test::TestInitiator init("init", {{0, addr, 32, Region::Triangles}});
    init.socket.bind(dram.tSocket);
    sc_core::sc_start();
    EXPECT_EQ(init.donePs[0], uint64_t(12 + 12 + 4) * 1000);
    ASSERT_EQ(init.data[0].size(), 32u);
    EXPECT_EQ(0, std::memcmp(init.data[0].data(), img.atAddress(addr, 32), 32)) << "DRAM serves the image bytes";
}

TEST(DramModule, LtReservationIdleReadMatchesAt)
{
    const MemoryImage img = smallImage();
    Dram dram("dram", simpleDram(), true, img, 1000000);
    test::TestInitiator init("init", {{0, img.base(Region::Triangles), 32, Region::Triangles}}, true);
    init.socket.bind(dram.tSocket);
    sc_core::sc_start();
    EXPECT_EQ(init.donePs[0], uint64_t(12 + 12 + 4) * 1000);
}

TEST(DramModule, SaturatedChannelStaysUnderPeak)
{
    const MemoryImage img = smallImage();
    const DramConfig cfg = simpleDram();
    Dram dram("dram", cfg, true, img, 1000000);
    std::vector<test::HarnessRead> reads;
    const uint64_t base = img.base(Region::Triangles);
    const uint32_t n = uint32_t(img.size(Region::Triangles) / 32);
    for (uint32_t i = 0; i < n; ++i) reads.push_back({0, base + uint64_t(i) * 32, 32, Region::Triangles});
    test::TestInitiator init("init", reads);
    init.socket.bind(dram.tSocket);
    sc_core::sc_start();
    uint64_t last = 0;
    for (uint64_t t : init.donePs) last = std::max(last, t);
    const double achieved = double(n) * 32.0 / (double(last) * 1e-12);
    EXPECT_LE(achieved, cfg.peakBytesPerSecond());
    EXPECT_GT(achieved, 0.5 * cfg.peakBytesPerSecond()) << "sequential reads should stream";
}
