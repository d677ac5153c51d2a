#include "SceneFixtures.h"

#include "RayGenerators.h"

namespace grug::test {

Scene emptyScene(const char* name)
{
    Scene s;
    s.name = name;
    s.materials.push_back(Material{});
    return s;
}

void addTriangle(Scene& s, glm::vec3 a, glm::vec3 b, glm::vec3 c)
{
    const uint32_t i = uint32_t(s.positions.size());
    s.positions.insert(s.positions.end(), {a, b, c});
    s.triangles.push_back({i, i + 1, i + 2});
    s.triMaterial.push_back(0);
}

Scene randomSoup(size_t n, uint64_t seed, float maxEdge)
{
    Scene s = emptyScene("soup");
    Rng r(seed);
    for (size_t i = 0; i < n; ++i) {
        const glm::vec3 c(r.uniform(), r.uniform(), r.uniform());
        auto jitter = [&] {
            return c + maxEdge * glm::vec3(r.range(-0.5f, 0.5f), r.range(-0.5f, 0.5f), r.range(-0.5f, 0.5f));
        };
        addTriangle(s, jitter(), jitter(), jitter());
    }
    return s;
}

Scene quadGrid(int nx, int ny)
{
    Scene s = emptyScene("quadgrid");
    for (int y = 0; y < ny; ++y)
        for (int x = 0; x < nx; ++x) {
            const glm::vec3 a(float(x), float(y), 0), b(float(x + 1), float(y), 0), c(float(x + 1), float(y + 1), 0),
                d(float(x), float(y + 1), 0);
            addTriangle(s, a, b, c);
            addTriangle(s, a, c, d);
        }
    return s;
}

} // namespace grug::test
