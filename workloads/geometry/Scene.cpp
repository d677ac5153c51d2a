#include "geometry/Scene.h"

#include <cmath>
#include <cstring>
#include <sstream>

#include "geometry/Error.h"
#include "geometry/Hash.h"

namespace grug {

Aabb Scene::bounds() const
{
    Aabb b;
    for (const auto& t : triangles)
        for (int k = 0; k < 3; ++k) b.extend(positions[t[k]]);
    return b;
}

uint64_t Scene::contentHash() const
{
    Fnv1a h;
    h.add(uint64_t(positions.size()));
    h.addBytes(positions.data(), positions.size() * sizeof(glm::vec3));
    h.add(uint64_t(triangles.size()));
    h.addBytes(triangles.data(), triangles.size() * sizeof(glm::uvec3));
    h.addBytes(triMaterial.data(), triMaterial.size() * sizeof(uint32_t));
    return h.value();
}

void Scene::validate(const std::string& origin) const
{
    for (size_t i = 0; i < positions.size(); ++i) {
        const auto& p = positions[i];
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
            std::ostringstream os;
            os << origin << ": vertex " << i << " is not finite (" << p.x << ", " << p.y << ", " << p.z << ")";
            throw InputError(os.str());
        }
    }
    for (size_t i = 0; i < triangles.size(); ++i)
        for (int k = 0; k < 3; ++k)
            if (triangles[i][k] >= positions.size()) {
                std::ostringstream os;
                os << origin << ": triangle " << i << " uses vertex " << triangles[i][k] << " but there are only "
                   << positions.size() << " vertices";
                throw InputError(os.str());
            }
    if (triMaterial.size() != triangles.size())
        throw InputError(origin + ": material list does not match the triangle count");
    for (size_t i = 0; i < triMaterial.size(); ++i)
        if (triMaterial[i] >= materials.size()) {
            std::ostringstream os;
            os << origin << ": triangle " << i << " uses material " << triMaterial[i] << " of " << materials.size();
            throw InputError(os.str());
        }
}

} // namespace grug
