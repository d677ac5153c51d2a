#include <chrono>
#include "HardSupport.h"
using namespace grug;
using namespace grug::hard;
TEST(Probe, K0N32)
{
    const Scene s = hardScene();
    auto b = buildGrugImage(s, {0, 32, Threshold::Cells, 1});
    auto rays = test::randomRays(s, 5, 1);
    expectMatchesBruteForce("probe", s, *b, rays);
    const GridSpace g = b->img.constants.grid();
    printf("shift %d cellOfUnits(5)=%u\n", g.cellShift(), g.cellOfUnits(5));
}
