// The shared table memory: units on one bank serialise, units on different banks
// run in parallel up to the port count.
#include <gtest/gtest.h>

#include "Harness.h"
#include "SceneFixtures.h"
#include "TableMemory.h"
#include "image/ImageBuilder.h"

using namespace grug;

namespace {
std::vector<uint64_t> run(uint32_t units, uint32_t banks, uint32_t ports, bool sameBank)
{
    const MemoryImage img = buildImage(test::randomSoup(100, 2), ImageBuildParams{});
    TableMemoryConfig c;
    c.banks = banks;
    c.ports = ports;
    c.latencyCycles = 2;
    c.periodPs = 1000;
    TableMemory table("table", c, img, units);
    std::vector<std::unique_ptr<test::TestInitiator>> inits;
    std::vector<uint64_t> addrs;
    const uint64_t base = img.base(Region::HashTable);
    for (uint32_t i = 0; i < units; ++i) {
        const uint64_t addr = base + (sameBank ? uint64_t(i) * banks : uint64_t(i)) * kHashEntryBytes;
        addrs.push_back(addr);
        inits.push_back(std::make_unique<test::TestInitiator>(
            ("u" + std::to_string(i)).c_str(), std::vector<test::HarnessRead>{{0, addr, 4, Region::HashTable}}));
        inits.back()->socket.bind(table.tSocket);
    }
    sc_core::sc_start();
    std::vector<uint64_t> done;
    for (uint32_t i = 0; i < units; ++i) {
        EXPECT_EQ(inits[i]->data[0].size(), 4u);
        EXPECT_EQ(0, std::memcmp(inits[i]->data[0].data(), img.atAddress(addrs[i], 4), 4)) << "served table bytes";
        done.push_back(inits[i]->donePs[0]);
    }
    std::sort(done.begin(), done.end());
    return done;
}
} // namespace

TEST(TableMemory, UnitsOnOneBankSerialise)
{
    const auto done = run(4, 8, 8, true);
    for (size_t k = 0; k < done.size(); ++k) EXPECT_EQ(done[k], (uint64_t(k) + 2) * 1000) << k;
}
