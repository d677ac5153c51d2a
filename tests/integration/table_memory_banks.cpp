// Separate process from table_memory.cpp's test: one SystemC elaboration each.
#include <gtest/gtest.h>

#include "Harness.h"
#include "SceneFixtures.h"
#include "TableMemory.h"
#include "image/ImageBuilder.h"

using namespace grug;

TEST(TableMemoryBanks, DifferentBanksRunInParallelUpToThePorts)
{
    const MemoryImage img = buildImage(test::randomSoup(100, 2), ImageBuildParams{});
    TableMemoryConfig c;
    c.banks = 8;
    c.ports = 2;
    c.latencyCycles = 2;
    c.periodPs = 1000;
    TableMemory table("table", c, img, 4);
    std::vector<std::unique_ptr<test::TestInitiator>> inits;
    const uint64_t base = img.base(Region::HashTable);
    for (uint32_t i = 0; i < 4; ++i) {
        inits.push_back(std::make_unique<test::TestInitiator>(
            ("u" + std::to_string(i)).c_str(),
            std::vector<test::HarnessRead>{{0, base + uint64_t(i) * kHashEntryBytes, 4, Region::HashTable}}));
        inits.back()->socket.bind(table.tSocket);
    }
    sc_core::sc_start();
    std::vector<uint64_t> done;
    for (uint32_t i = 0; i < 4; ++i) {
        done.push_back(inits[i]->donePs[0]);
        EXPECT_EQ(0, std::memcmp(inits[i]->data[0].data(), img.atAddress(base + uint64_t(i) * kHashEntryBytes, 4), 4));
    }
    std::sort(done.begin(), done.end());
    // Two ports: two accesses start per cycle.
    EXPECT_EQ(done, (std::vector<uint64_t>{2000, 2000, 3000, 3000}));
}
