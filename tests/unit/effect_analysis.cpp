// Scene effect analysis: which of shadows, reflections, refractions and AO a scene
// calls for, what the policy makes of it, and the per-effect triangle counts; on
// hand-built scenes, the shared benchmark scenes and the procedural ones.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "SceneInfo.h"
#include "TestSupport.h"
#include "effects/EffectAnalysis.h"
#include "procedural/Procedural.h"
#include "scene/GltfLoader.h"

namespace grug {
namespace {

using Mode = EffectPolicy::Mode;

// A scene with one material per entry of `trisPerMaterial`, each used by that many
// (tiny, disjoint) triangles; 0 makes an unused material.
Scene makeScene(const std::vector<Material>& mats, const std::vector<uint32_t>& trisPerMaterial)
{
    Scene s;
    s.name = "test";
    s.materials = mats;
    for (uint32_t m = 0; m < trisPerMaterial.size(); ++m)
        for (uint32_t i = 0; i < trisPerMaterial[m]; ++i) {
            const uint32_t base = uint32_t(s.positions.size());
            const float x = float(s.triangles.size());
            s.positions.push_back({x, 0, 0});
            s.positions.push_back({x + 1, 0, 0});
            s.positions.push_back({x, 1, 0});
            s.triangles.push_back({base, base + 1, base + 2});
            s.triMaterial.push_back(m);
        }
    s.validate("test");
    return s;
}

Material named(const std::string& name)
{
    Material m;
    m.name = name;
    return m;
}

bool anyReasonContains(const EffectReport::Effect& e, const std::string& text)
{
    return std::any_of(e.reasons.begin(), e.reasons.end(),
                       [&](const std::string& r) { return r.find(text) != std::string::npos; });
}

std::string reasonsOf(const EffectReport::Effect& e)
{
    std::string all;
    for (const auto& r : e.reasons) all += "\n  " + r;
    return all;
}

void expectNothing(const EffectReport& r)
{
    for (const EffectReport::Effect* e : {&r.shadows, &r.reflections, &r.refractions, &r.ao}) {
        EXPECT_FALSE(e->calledFor) << e->name << reasonsOf(*e);
        EXPECT_FALSE(e->enabled) << e->name << reasonsOf(*e);
        EXPECT_FALSE(e->reasons.empty()) << e->name << ": a disabled effect still says why";
    }
    EXPECT_TRUE(r.punctualLights.empty());
    EXPECT_EQ(r.emissiveTriangles, 0u);
    EXPECT_TRUE(r.emissiveMaterials.empty());
    EXPECT_TRUE(r.reflectiveMaterials.empty());
    EXPECT_TRUE(r.refractiveMaterials.empty());
    for (uint8_t f : r.materialReflects) EXPECT_EQ(f, 0);
    for (uint8_t f : r.materialRefracts) EXPECT_EQ(f, 0);
}

TEST(EffectAnalysis, PlainSceneCallsForNothing)
{
    const Scene s = makeScene({named("grey"), named("white")}, {3, 2});
    const EffectReport r = analyseEffects(s, EffectPolicy{});
    expectNothing(r);
    EXPECT_EQ(r.shadows.name, "shadows");
    EXPECT_EQ(r.reflections.name, "reflections");
    EXPECT_EQ(r.refractions.name, "refractions");
    EXPECT_EQ(r.ao.name, "ao");
    EXPECT_EQ(r.shadows.mode, "auto");
    EXPECT_EQ(r.ao.mode, "off");
    EXPECT_EQ(r.shadows.triangles, 0u);
    EXPECT_EQ(r.reflections.triangles, 0u);
    EXPECT_EQ(r.refractions.triangles, 0u);
    EXPECT_EQ(r.ao.triangles, 5u); // every surface would cast AO rays
    EXPECT_EQ(r.materialReflects.size(), 2u);
    EXPECT_EQ(r.materialRefracts.size(), 2u);
}

TEST(EffectAnalysis, PunctualLightsCallForShadows)
{
    Scene s = makeScene({named("grey")}, {4});
    Light sun;
    sun.name = "Sun01";
    sun.type = LightType::Point;
    Light spot;
    spot.name = "Spot";
    spot.type = LightType::Spot;
    Light dir; // unnamed: named by its index
    dir.type = LightType::Directional;
    s.lights = {sun, spot, dir};
    const EffectReport r = analyseEffects(s, EffectPolicy{});
    EXPECT_TRUE(r.shadows.calledFor);
    EXPECT_TRUE(r.shadows.enabled);
    EXPECT_EQ(r.shadows.triangles, 0u); // no emissive geometry
    EXPECT_EQ(r.emissiveTriangles, 0u);
    EXPECT_EQ(r.punctualLights, (std::vector<std::string>{"Sun01 (point)", "Spot (spot)", "#2 (directional)"}));
    EXPECT_TRUE(anyReasonContains(r.shadows, "light 'Sun01' (point)")) << reasonsOf(r.shadows);
    EXPECT_TRUE(anyReasonContains(r.shadows, "light 'Spot' (spot)")) << reasonsOf(r.shadows);
    EXPECT_TRUE(anyReasonContains(r.shadows, "light #2 (directional)")) << reasonsOf(r.shadows);
    EXPECT_FALSE(r.reflections.calledFor);
    EXPECT_FALSE(r.refractions.calledFor);
}

TEST(EffectAnalysis, UsedEmissiveMaterialIsAnAreaLight)
{
    Material light = named("light");
    light.emissive = {1.0f, 0.5f, 0.0f};
    light.emissiveStrength = 17.0f;
    const Scene s = makeScene({named("wall"), light}, {10, 3});
    const EffectReport r = analyseEffects(s, EffectPolicy{});
    EXPECT_TRUE(r.shadows.calledFor);
    EXPECT_TRUE(r.shadows.enabled);
    EXPECT_EQ(r.emissiveTriangles, 3u);
    EXPECT_EQ(r.shadows.triangles, 3u);
    EXPECT_EQ(r.emissiveMaterials, std::vector<uint32_t>{1});
    EXPECT_TRUE(r.punctualLights.empty());
    EXPECT_TRUE(anyReasonContains(r.shadows, "material 'light' emissive (1, 0.5, 0) x 17 on 3 triangles"))
        << reasonsOf(r.shadows);
}

TEST(EffectAnalysis, UnusedOrDarkEmissiveMaterialIsNoLight)
{
    Material unused = named("unused_light");
    unused.emissive = {1.0f, 1.0f, 1.0f};
    Material zeroStrength = named("zero_strength");
    zeroStrength.emissive = {1.0f, 1.0f, 1.0f};
    zeroStrength.emissiveStrength = 0.0f;
    Material black = named("black");
    black.emissive = {0.0f, 0.0f, 0.0f};
    black.emissiveStrength = 50.0f;
    const Scene s = makeScene({named("wall"), unused, zeroStrength, black}, {2, 0, 2, 2});
    const EffectReport r = analyseEffects(s, EffectPolicy{});
    expectNothing(r);
    EXPECT_TRUE(anyReasonContains(r.shadows, "no light")) << reasonsOf(r.shadows);
}

TEST(EffectAnalysis, MetallicAtOrAboveThresholdReflects)
{
    Material mirror = named("mirror");
    mirror.metallic = 1.0f;
    mirror.roughness = 0.0f;
    Material almost = named("almost");
    almost.metallic = 0.49f;
    almost.roughness = 0.0f;
    Material exact = named("exact");
    exact.metallic = 0.5f;
    exact.roughness = 0.0f;
    Material unusedMirror = named("unused_mirror");
    unusedMirror.metallic = 1.0f;
    unusedMirror.roughness = 0.0f;
    const Scene s = makeScene({named("wall"), mirror, almost, exact, unusedMirror}, {5, 7, 11, 13, 0});
    const EffectReport r = analyseEffects(s, EffectPolicy{});
    EXPECT_TRUE(r.reflections.calledFor);
    EXPECT_TRUE(r.reflections.enabled);
    EXPECT_EQ(r.reflectiveMaterials, (std::vector<uint32_t>{1, 3}));
    EXPECT_EQ(r.reflections.triangles, 7u + 13u);
    EXPECT_EQ(r.materialReflects, (std::vector<uint8_t>{0, 1, 0, 1, 0}));
    EXPECT_TRUE(anyReasonContains(r.reflections,
                                  "material 'mirror' metallic 1.00 >= 0.50 and roughness 0.00 <= 0.10 on 7 triangles"))
        << reasonsOf(r.reflections);
    EXPECT_FALSE(anyReasonContains(r.reflections, "almost")) << reasonsOf(r.reflections);
    EXPECT_FALSE(r.shadows.calledFor);
    EXPECT_FALSE(r.refractions.calledFor);

    // Only 0.49: below the threshold, nothing reflects; a lower threshold changes that.
    const Scene s2 = makeScene({named("wall"), almost}, {1, 1});
    EXPECT_FALSE(analyseEffects(s2, EffectPolicy{}).reflections.calledFor);
    EffectPolicy low;
    low.metallicThreshold = 0.4f;
    EXPECT_TRUE(analyseEffects(s2, low).reflections.calledFor);
}

TEST(EffectAnalysis, OnlySmoothMetalsAreMirrors)
{
    // glTF's default material is a rough metal (metallic 1, roughness 1): no mirror.
    Material gltfDefault = named("default");
    gltfDefault.metallic = 1.0f;
    ASSERT_EQ(gltfDefault.roughness, 1.0f);
    Material brushed = named("brushed");
    brushed.metallic = 1.0f;
    brushed.roughness = std::nextafter(0.1f, 1.0f);
    Material polished = named("polished");
    polished.metallic = 1.0f;
    polished.roughness = 0.1f; // the threshold itself is a mirror
    const Scene rough = makeScene({gltfDefault, brushed}, {4, 6});
    const EffectReport r = analyseEffects(rough, EffectPolicy{});
    EXPECT_FALSE(r.reflections.calledFor) << reasonsOf(r.reflections);
    EXPECT_FALSE(r.reflections.enabled);
    EXPECT_EQ(r.materialReflects, (std::vector<uint8_t>{0, 0}));
    EXPECT_TRUE(anyReasonContains(
        r.reflections, "material 'default' metallic 1.00 is rough (1.00 > 0.10): glossy, no mirror ray, on 4 "
                       "triangles"))
        << reasonsOf(r.reflections);
    EXPECT_TRUE(anyReasonContains(r.reflections, "with roughness <= 0.10")) << reasonsOf(r.reflections);

    const EffectReport m = analyseEffects(makeScene({gltfDefault, polished}, {4, 6}), EffectPolicy{});
    EXPECT_TRUE(m.reflections.calledFor);
    EXPECT_EQ(m.materialReflects, (std::vector<uint8_t>{0, 1}));
    EXPECT_EQ(m.reflections.triangles, 6u);

    // The threshold is a config key: raised, the brushed metal is a mirror too.
    EffectPolicy lenient;
    lenient.mirrorMaxRoughness = 0.5f;
    EXPECT_EQ(analyseEffects(rough, lenient).materialReflects, (std::vector<uint8_t>{0, 1}));
    EffectsParams e;
    e.mirrorMaxRoughness = 0.3;
    EXPECT_FLOAT_EQ(effectPolicyFrom(e).mirrorMaxRoughness, 0.3f);
}

TEST(EffectAnalysis, DefaultSpecularNeverCallsForReflections)
{
    Material smooth = named("smooth_plastic"); // glTF default specular 1.0
    smooth.roughness = 0.0f;
    Material hot = named("hot_specular"); // out of the extension's [0, 1]
    hot.specular = 1.5f;
    hot.roughness = 0.1f;
    Material hotRough = named("hot_rough");
    hotRough.specular = 1.5f;
    hotRough.roughness = 0.5f;
    const Scene s = makeScene({smooth, hot, hotRough}, {2, 3, 4});
    const EffectReport r = analyseEffects(s, EffectPolicy{});
    EXPECT_EQ(r.reflectiveMaterials, std::vector<uint32_t>{1});
    EXPECT_EQ(r.reflections.triangles, 3u);
    EXPECT_TRUE(anyReasonContains(r.reflections, "material 'hot_specular' specular 1.50 > 1.00 and roughness 0.10"))
        << reasonsOf(r.reflections);

    // A lower threshold makes every smooth dielectric with the default lobe reflect.
    EffectPolicy p;
    p.specularThreshold = 0.5f;
    EXPECT_EQ(analyseEffects(s, p).reflectiveMaterials, (std::vector<uint32_t>{0, 1}));
}

TEST(EffectAnalysis, TransmissionRefracts)
{
    Material glass = named("glass");
    glass.transmission = 1.0f;
    glass.ior = 2.5f;
    Material unusedGlass = named("unused_glass");
    unusedGlass.transmission = 0.5f;
    const Scene s = makeScene({named("wall"), glass, unusedGlass}, {4, 6, 0});
    const EffectReport r = analyseEffects(s, EffectPolicy{});
    EXPECT_TRUE(r.refractions.calledFor);
    EXPECT_TRUE(r.refractions.enabled);
    EXPECT_EQ(r.refractiveMaterials, std::vector<uint32_t>{1});
    EXPECT_EQ(r.refractions.triangles, 6u);
    EXPECT_EQ(r.materialRefracts, (std::vector<uint8_t>{0, 1, 0}));
    EXPECT_TRUE(anyReasonContains(r.refractions, "material 'glass' transmission 1.00 (ior 2.5) on 6 triangles"))
        << reasonsOf(r.refractions);
    EXPECT_FALSE(r.reflections.calledFor); // glass alone is not a mirror here
}

// A scene that calls for shadows, reflections and refractions, and one that calls for none.
Scene richScene()
{
    Material light = named("light");
    light.emissive = {1, 1, 1};
    Material mirror = named("mirror");
    mirror.metallic = 1.0f;
    mirror.roughness = 0.05f;
    Material glass = named("glass");
    glass.transmission = 1.0f;
    return makeScene({named("wall"), light, mirror, glass}, {8, 2, 3, 5});
}

TEST(EffectAnalysis, TriangleCountsAreExact)
{
    const EffectReport r = analyseEffects(richScene(), EffectPolicy{});
    EXPECT_EQ(r.shadows.triangles, 2u);
    EXPECT_EQ(r.emissiveTriangles, 2u);
    EXPECT_EQ(r.reflections.triangles, 3u);
    EXPECT_EQ(r.refractions.triangles, 5u);
    EXPECT_EQ(r.ao.triangles, 18u);
    EXPECT_EQ(r.emissiveMaterials, std::vector<uint32_t>{1});
    EXPECT_EQ(r.reflectiveMaterials, std::vector<uint32_t>{2});
    EXPECT_EQ(r.refractiveMaterials, std::vector<uint32_t>{3});
}

struct EffectSlot {
    const char* name;
    Mode EffectPolicy::*mode;
    EffectReport::Effect EffectReport::*effect;
};

const EffectSlot kSlots[] = {
    {"shadows", &EffectPolicy::shadows, &EffectReport::shadows},
    {"reflections", &EffectPolicy::reflections, &EffectReport::reflections},
    {"refractions", &EffectPolicy::refractions, &EffectReport::refractions},
};

TEST(EffectAnalysis, PolicyOffDisablesWhatTheSceneCallsFor)
{
    for (const EffectSlot& slot : kSlots) {
        SCOPED_TRACE(slot.name);
        EffectPolicy p;
        p.*slot.mode = Mode::Off;
        const EffectReport r = analyseEffects(richScene(), p);
        const EffectReport::Effect& e = r.*slot.effect;
        EXPECT_TRUE(e.calledFor);
        EXPECT_FALSE(e.enabled);
        EXPECT_EQ(e.mode, "off");
        EXPECT_EQ(e.reasons.front(), std::string("disabled by config (effects.") + slot.name + " = off)");
        // The other effects are untouched.
        for (const EffectSlot& other : kSlots)
            if (&other != &slot) {
                EXPECT_TRUE((r.*other.effect).enabled) << other.name;
            }
    }
    EffectPolicy allOff;
    allOff.reflections = allOff.refractions = Mode::Off;
    const EffectReport r = analyseEffects(richScene(), allOff);
    for (uint8_t f : r.materialReflects) EXPECT_EQ(f, 0);
    for (uint8_t f : r.materialRefracts) EXPECT_EQ(f, 0);
    EXPECT_EQ(r.reflectiveMaterials, std::vector<uint32_t>{2}); // still what the scene holds
}

TEST(EffectAnalysis, PolicyOnForcesWhatTheSceneDoesNotCallFor)
{
    const Scene plain = makeScene({named("a"), named("b")}, {1, 2});
    for (const EffectSlot& slot : kSlots) {
        SCOPED_TRACE(slot.name);
        EffectPolicy p;
        p.*slot.mode = Mode::On;
        const EffectReport r = analyseEffects(plain, p);
        const EffectReport::Effect& e = r.*slot.effect;
        EXPECT_FALSE(e.calledFor);
        EXPECT_TRUE(e.enabled);
        EXPECT_EQ(e.mode, "on");
        EXPECT_EQ(e.reasons.front(), std::string("forced by config (effects.") + slot.name + " = on)");
        for (const EffectSlot& other : kSlots)
            if (&other != &slot) {
                EXPECT_FALSE((r.*other.effect).enabled) << other.name;
            }
    }
    // A forced effect no material calls for applies to every material.
    EffectPolicy on;
    on.reflections = on.refractions = Mode::On;
    const EffectReport r = analyseEffects(plain, on);
    EXPECT_EQ(r.materialReflects, (std::vector<uint8_t>{1, 1}));
    EXPECT_EQ(r.materialRefracts, (std::vector<uint8_t>{1, 1}));
    EXPECT_TRUE(r.reflectiveMaterials.empty());
    // ... and one that some material calls for is the same as auto.
    const EffectReport rich = analyseEffects(richScene(), on);
    EXPECT_EQ(rich.materialReflects, (std::vector<uint8_t>{0, 0, 1, 0}));
    EXPECT_EQ(rich.materialRefracts, (std::vector<uint8_t>{0, 0, 0, 1}));
    EXPECT_FALSE(anyReasonContains(rich.reflections, "forced")) << reasonsOf(rich.reflections);
}

TEST(EffectAnalysis, PolicyAutoFollowsTheScene)
{
    EffectPolicy p; // all auto but AO
    const EffectReport rich = analyseEffects(richScene(), p);
    const EffectReport plain = analyseEffects(makeScene({named("a")}, {1}), p);
    for (const EffectSlot& slot : kSlots) {
        SCOPED_TRACE(slot.name);
        EXPECT_TRUE((rich.*slot.effect).enabled);
        EXPECT_FALSE((plain.*slot.effect).enabled);
        EXPECT_EQ((rich.*slot.effect).mode, "auto");
    }
}

TEST(EffectAnalysis, AmbientOcclusionOnlyWhenOn)
{
    for (Mode m : {Mode::Off, Mode::Auto}) {
        EffectPolicy p;
        p.ao = m;
        const EffectReport r = analyseEffects(richScene(), p);
        EXPECT_FALSE(r.ao.calledFor);
        EXPECT_FALSE(r.ao.enabled) << effectModeName(m);
        EXPECT_EQ(r.ao.mode, effectModeName(m));
    }
    EffectPolicy p;
    p.ao = Mode::On;
    p.aoRays = 8;
    const EffectReport r = analyseEffects(makeScene({named("a")}, {3}), p);
    EXPECT_FALSE(r.ao.calledFor); // a rendering choice, never the scene's
    EXPECT_TRUE(r.ao.enabled);
    EXPECT_EQ(r.ao.triangles, 3u);
    EXPECT_TRUE(anyReasonContains(r.ao, "8 rays per primary hit")) << reasonsOf(r.ao);
    EXPECT_FALSE(r.shadows.enabled);
}

TEST(EffectAnalysis, MaxDepthZeroLeavesNoBounce)
{
    EffectPolicy p;
    p.maxDepth = 0;
    const EffectReport r = analyseEffects(richScene(), p);
    EXPECT_TRUE(r.reflections.calledFor);
    EXPECT_FALSE(r.reflections.enabled);
    EXPECT_FALSE(r.refractions.enabled);
    EXPECT_TRUE(r.shadows.enabled); // shadow rays are not bounces
    for (uint8_t f : r.materialReflects) EXPECT_EQ(f, 0);
    EXPECT_TRUE(anyReasonContains(r.reflections, "max_depth = 0")) << reasonsOf(r.reflections);
}

TEST(EffectAnalysis, ReasonListsAreCapped)
{
    std::vector<Material> mats;
    for (int i = 0; i < 40; ++i) {
        Material m = named("m" + std::to_string(i));
        m.metallic = 1.0f;
        m.roughness = 0.0f;
        mats.push_back(m);
    }
    const EffectReport r = analyseEffects(makeScene(mats, std::vector<uint32_t>(40, 1)), EffectPolicy{});
    EXPECT_EQ(r.reflectiveMaterials.size(), 40u);
    EXPECT_EQ(r.reflections.reasons.size(), kMaxListedReasons + 1);
    EXPECT_EQ(r.reflections.reasons.back(), "... and 24 more reflective materials");
}

TEST(EffectAnalysis, PolicyFromConfigParams)
{
    EffectsParams e;
    e.shadows = EffectsParams::Mode::Off;
    e.reflections = EffectsParams::Mode::On;
    e.ao = EffectsParams::Mode::Auto;
    e.metallicThreshold = 0.25;
    e.maxDepth = 5;
    e.aoRays = 9;
    const EffectPolicy p = effectPolicyFrom(e);
    EXPECT_EQ(p.shadows, Mode::Off);
    EXPECT_EQ(p.reflections, Mode::On);
    EXPECT_EQ(p.refractions, Mode::Auto);
    EXPECT_EQ(p.ao, Mode::Auto);
    EXPECT_FLOAT_EQ(p.metallicThreshold, 0.25f);
    EXPECT_EQ(p.maxDepth, 5);
    EXPECT_EQ(p.aoRays, 9);
}

// --- Shared benchmark scenes ----------------------------------------------------

EffectReport analyseFile(const std::string& path)
{
    const Scene s = loadGltf(path, LoadOptions{});
    return analyseEffects(s, EffectPolicy{});
}

std::vector<std::string> materialNames(const Scene& s, const std::vector<uint32_t>& ids)
{
    std::vector<std::string> names;
    for (uint32_t m : ids) names.push_back(s.materials[m].name);
    return names;
}

TEST(EffectAnalysisScenes, CornellBoxHasOnlyTheEmissiveLight)
{
    GRUG_REQUIRE_SHARED_SCENE(path, "cornell_box.glb");
    const Scene s = loadGltf(path, LoadOptions{});
    const EffectReport r = analyseEffects(s, EffectPolicy{});
    EXPECT_TRUE(r.shadows.enabled);
    EXPECT_TRUE(r.punctualLights.empty());
    EXPECT_EQ(materialNames(s, r.emissiveMaterials), std::vector<std::string>{"light"});
    EXPECT_GT(r.emissiveTriangles, 0u);
    EXPECT_TRUE(anyReasonContains(r.shadows, "material 'light' emissive")) << reasonsOf(r.shadows);
    EXPECT_FALSE(r.reflections.calledFor);
    EXPECT_FALSE(r.refractions.calledFor);
    EXPECT_FALSE(r.ao.enabled);
}

TEST(EffectAnalysisScenes, CornellBoxSpheresReflectsAndRefracts)
{
    GRUG_REQUIRE_SHARED_SCENE(path, "cornell_box_spheres.glb");
    const Scene s = loadGltf(path, LoadOptions{});
    const EffectReport r = analyseEffects(s, EffectPolicy{});
    EXPECT_TRUE(r.shadows.enabled);
    EXPECT_EQ(materialNames(s, r.emissiveMaterials), std::vector<std::string>{"light"});
    EXPECT_TRUE(r.reflections.enabled);
    EXPECT_EQ(materialNames(s, r.reflectiveMaterials), std::vector<std::string>{"leftSphere"});
    EXPECT_TRUE(r.refractions.enabled);
    EXPECT_EQ(materialNames(s, r.refractiveMaterials), std::vector<std::string>{"rightSphere"});
    uint64_t left = 0;
    for (size_t t = 0; t < s.triangles.size(); ++t) left += s.materials[s.triMaterial[t]].name == "leftSphere";
    EXPECT_EQ(r.reflections.triangles, left);
}

TEST(EffectAnalysisScenes, StanfordBunnyCallsForNothing)
{
    GRUG_REQUIRE_SHARED_SCENE(path, "stanford_bunny.glb");
    expectNothing(analyseFile(path));
}

TEST(EffectAnalysisScenes, SponzaHasOnePointLight)
{
    GRUG_REQUIRE_SHARED_SCENE(path, "sponza_dabrovic.glb");
    const EffectReport r = analyseFile(path);
    EXPECT_TRUE(r.shadows.enabled);
    EXPECT_EQ(r.punctualLights, std::vector<std::string>{"Sun01 (point)"});
    EXPECT_EQ(r.emissiveTriangles, 0u);
    EXPECT_TRUE(anyReasonContains(r.shadows, "light 'Sun01' (point)")) << reasonsOf(r.shadows);
    EXPECT_FALSE(r.reflections.calledFor);
    EXPECT_FALSE(r.refractions.calledFor);
}

// --- Procedural scenes -----------------------------------------------------------

TEST(EffectAnalysisScenes, ProceduralRoomCallsForEverything)
{
    const Scene s = makeProcedural("proc:room:3000:1");
    const EffectReport r = analyseEffects(s, EffectPolicy{});
    EXPECT_TRUE(r.shadows.enabled);
    EXPECT_EQ(r.punctualLights.size(), 1u);
    EXPECT_EQ(materialNames(s, r.emissiveMaterials), std::vector<std::string>{"ceiling_panel"});
    EXPECT_EQ(r.emissiveTriangles, 2u);
    EXPECT_EQ(materialNames(s, r.reflectiveMaterials), std::vector<std::string>{"mirror"});
    EXPECT_EQ(materialNames(s, r.refractiveMaterials), std::vector<std::string>{"glass"});
    EXPECT_TRUE(r.reflections.enabled);
    EXPECT_TRUE(r.refractions.enabled);
    EXPECT_GT(r.reflections.triangles, 0u);
    EXPECT_EQ(r.reflections.triangles, r.refractions.triangles); // two spheres of the same tessellation
}

TEST(EffectAnalysisScenes, ProceduralForestCallsForNothing)
{
    expectNothing(analyseEffects(makeProcedural("proc:forest"), EffectPolicy{}));
}

TEST(EffectAnalysisScenes, SceneInfoJsonMatchesTheReport)
{
    const Scene s = makeProcedural("proc:room:3000:1");
    const EffectPolicy p;
    const EffectReport r = analyseEffects(s, p);
    const nlohmann::json j = sceneInfoJson(s, "proc:room:3000:1", p, r);
    EXPECT_EQ(j["triangles"].get<uint64_t>(), s.triangles.size());
    EXPECT_EQ(j["effects"]["reflections"]["triangles"].get<uint64_t>(), r.reflections.triangles);
    EXPECT_TRUE(j["effects"]["shadows"]["enabled"].get<bool>());
    EXPECT_FALSE(j["effects"]["ao"]["enabled"].get<bool>());
    EXPECT_EQ(j["reflective_materials"][0]["name"], "mirror");
    const std::string text = sceneInfoText(j);
    EXPECT_NE(text.find("reflections"), std::string::npos) << text;
    EXPECT_NE(text.find("material 'mirror' metallic 1.00 >= 0.50 and roughness 0.05 <= 0.10"), std::string::npos)
        << text;
}

} // namespace
} // namespace grug
