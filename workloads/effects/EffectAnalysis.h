// Which ray effects a scene calls for (BRIEF §3.6): shadows when there is a light,
// reflections from reflective materials, refractions where there is transmission,
// ambient occlusion only on request. The report is the single answer the ray
// generator and the machine builder ask, so a scene without lights pays nothing
// for shadows: no shadow rays, no shadow queues, no shadow modules.
//
// Rules (all on materials used by at least one triangle; an unused material calls
// for nothing, because no ray can ever hit it):
//   lights      KHR_lights_punctual lights (point, spot, directional), plus area
//               lights: triangles whose material emits (emissive * emissiveStrength
//               > 0 on some channel).
//   shadows     called for iff the scene has any light.
//   reflections called for iff a material is a mirror: metallic >= metallicThreshold
//               with roughness <= mirrorMaxRoughness (a rough metal is glossy: one
//               mirror ray would trace the wrong reflection, and glossy sampling is
//               not modelled, docs/EFFECTS.md; glTF's default material, metallic 1
//               and roughness 1, is such a rough metal), or is
//               a smooth dielectric whose KHR_materials_specular factor is above
//               specularThreshold (specular > specularThreshold and roughness <=
//               specularMaxRoughness). glTF gives every material specular 1.0 and
//               the extension limits the factor to [0, 1], so with the default
//               threshold 1.0 only an out-of-range factor counts: the default
//               specular lobe (F0 = 0.04, present on every dielectric) never calls
//               for reflection rays, and metallic decides in practice. Lowering
//               specularThreshold below 1 makes every smooth dielectric reflect.
//   refractions called for iff a material has transmission > 0.
//   ao          never called for by a scene; enabled only when the policy says On
//               (Auto means Off for AO).
// Policy per effect: Off disables, Auto follows the scene, On forces the effect.
// A forced effect that no material calls for applies to every material (so it
// does real work); one that some material calls for is the same as Auto.
// maxDepth 0 leaves no bounce for reflection or refraction rays, so it disables
// both. Reason lists name at most kMaxListedReasons lights or materials each.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "geometry/Scene.h"

namespace grug {

struct EffectPolicy {
    enum class Mode { Auto, Off, On };
    Mode shadows = Mode::Auto, reflections = Mode::Auto, refractions = Mode::Auto, ao = Mode::Off;
    float metallicThreshold = 0.5f;
    float mirrorMaxRoughness = 0.1f; // a metal rougher than this is not a mirror
    // Strictly above: with the glTF default (1.0) no in-spec specular factor counts.
    float specularThreshold = 1.0f;
    float specularMaxRoughness = 0.2f; // a specular lobe rougher than this is not a mirror
    int maxDepth = 2;
    int aoRays = 4;
    int areaLightSamples = 1;
};

const char* effectModeName(EffectPolicy::Mode m); // "auto", "off", "on"

constexpr size_t kMaxListedReasons = 16;

struct EffectReport {
    // One effect: whether the scene calls for it, whether it runs after the policy,
    // and why, in words a person can check against the scene file.
    struct Effect {
        std::string name; // shadows, reflections, refractions, ao
        bool calledFor = false;
        bool enabled = false;
        std::string mode; // the policy's mode: auto, off, on
        std::vector<std::string> reasons;
        // Triangles whose material calls for the effect (reflections, refractions);
        // the emissive triangles (shadows: punctual lights are in punctualLights);
        // every triangle (ao: every surface would cast AO rays).
        uint64_t triangles = 0;
    };
    Effect shadows, reflections, refractions, ao;
    std::vector<std::string> punctualLights; // "Sun01 (point)"
    uint64_t emissiveTriangles = 0;          // area lights
    // Used materials (by index, ascending) that emit, reflect, refract.
    std::vector<uint32_t> emissiveMaterials, reflectiveMaterials, refractiveMaterials;
    // Per material (size = materials.size()): 1 when a hit on it spawns that ray
    // type in this run, i.e. after the policy (all 0 when the effect is disabled).
    std::vector<uint8_t> materialReflects, materialRefracts;
};

EffectReport analyseEffects(const Scene& s, const EffectPolicy& p);

} // namespace grug
