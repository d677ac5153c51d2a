// The project's own scene type. Loaders and generators produce it; nothing
// downstream sees tinygltf. Vertices are in world space (node transforms applied).
//
// Global triangle order: triangles are numbered in the order the loader emits
// them, which for glTF is documented in scene/GltfLoader.h. Every hit, image
// and stat refers to triangles by this index.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "geometry/Aabb.h"

namespace grug {

struct Material {
    std::string name;
    glm::vec3 baseColor{0.8f};
    float alpha = 1.0f;
    float metallic = 0.0f;
    float roughness = 1.0f;
    glm::vec3 emissive{0.0f};      // emissiveFactor
    float emissiveStrength = 1.0f; // KHR_materials_emissive_strength
    float transmission = 0.0f;     // KHR_materials_transmission
    float ior = 1.5f;              // KHR_materials_ior
    float specular = 1.0f;         // KHR_materials_specular factor (glTF default 1)
    bool doubleSided = false;
};

struct Camera {
    std::string name;
    glm::vec3 eye{0.0f};
    glm::vec3 forward{0.0f, 0.0f, -1.0f}; // unit
    glm::vec3 up{0.0f, 1.0f, 0.0f};       // unit, orthogonal to forward
    float yfov = 0.8f;                    // radians
    float aspect = 0.0f;                  // 0: take it from the image size
};

enum class LightType : uint8_t { Point, Spot, Directional };
inline const char* lightTypeName(LightType t)
{
    switch (t) {
    case LightType::Point:
        return "point";
    case LightType::Spot:
        return "spot";
    case LightType::Directional:
        return "directional";
    }
    return "point";
}

struct Light {
    std::string name;
    LightType type = LightType::Point;
    glm::vec3 position{0.0f};
    glm::vec3 direction{0.0f, 0.0f, -1.0f}; // unit; the way the light shines
    glm::vec3 color{1.0f};
    float intensity = 1.0f;
    float range = 0.0f; // 0: infinite
    float innerCone = 0.0f;
    float outerCone = 0.7853982f;
};

struct Scene {
    std::string name;
    std::vector<glm::vec3> positions;  // world space
    std::vector<glm::vec3> normals;    // per vertex; empty when the source had none
    std::vector<glm::uvec3> triangles; // global triangle order
    std::vector<uint32_t> triMaterial; // per triangle, index into materials
    std::vector<Material> materials;   // at least one
    std::vector<Camera> cameras;
    std::vector<Light> lights;
    std::vector<std::string> warnings; // things skipped while loading

    size_t triangleCount() const { return triangles.size(); }
    Aabb bounds() const;
    // FNV-1a over positions, triangles, materials ids: keys the memory-image cache.
    uint64_t contentHash() const;
    // Throws InputError naming `origin` when indices are out of range or a vertex is not finite.
    void validate(const std::string& origin) const;
};

} // namespace grug
