// Scene effect analysis: the rules are documented in EffectAnalysis.h.
#include "effects/EffectAnalysis.h"

#include <cstdio>

namespace grug {

namespace {

std::string num(const char* fmt, double v)
{
    char buf[64];
    std::snprintf(buf, sizeof buf, fmt, v);
    return buf;
}

std::string quoted(const std::string& name, const char* kind, size_t index)
{
    if (name.empty()) return std::string(kind) + " #" + std::to_string(index);
    return std::string(kind) + " '" + name + "'";
}

std::string triangleWord(uint64_t n)
{
    return std::to_string(n) + (n == 1 ? " triangle" : " triangles");
}

bool emits(const Material& m)
{
    for (int k = 0; k < 3; ++k)
        if (m.emissive[k] * m.emissiveStrength > 0.0f) return true;
    return false;
}

bool metallic(const Material& m, const EffectPolicy& p)
{
    return m.metallic >= p.metallicThreshold;
}

bool reflectsByMetallic(const Material& m, const EffectPolicy& p)
{
    return metallic(m, p) && m.roughness <= p.mirrorMaxRoughness;
}

bool reflectsBySpecular(const Material& m, const EffectPolicy& p)
{
    return m.specular > p.specularThreshold && m.roughness <= p.specularMaxRoughness;
}

bool refracts(const Material& m)
{
    return m.transmission > 0.0f;
}

// Appends one reason per item, capped so a scene with thousands of materials
// still gives a readable report; the rest is summed up in one line.
class ReasonList {
public:
    explicit ReasonList(std::vector<std::string>& out, const char* what) : m_out(out), m_what(what) {}
    void add(const std::string& r)
    {
        if (m_count++ < kMaxListedReasons) m_out.push_back(r);
    }
    ~ReasonList()
    {
        if (m_count > kMaxListedReasons)
            m_out.push_back("... and " + std::to_string(m_count - kMaxListedReasons) + " more " + m_what);
    }
    ReasonList(const ReasonList&) = delete;
    ReasonList& operator=(const ReasonList&) = delete;

private:
    std::vector<std::string>& m_out;
    const char* m_what;
    size_t m_count = 0;
};

// The policy's verdict on a scene's answer. `key` is the config key for messages;
// `none` says why the scene does not call for the effect.
void applyMode(EffectReport::Effect& e, EffectPolicy::Mode mode, const std::string& key, const std::string& none)
{
    e.mode = effectModeName(mode);
    std::vector<std::string> head;
    switch (mode) {
    case EffectPolicy::Mode::Off:
        e.enabled = false;
        head.push_back("disabled by config (" + key + " = off)");
        break;
    case EffectPolicy::Mode::On:
        e.enabled = true;
        if (!e.calledFor) head.push_back("forced by config (" + key + " = on)");
        break;
    case EffectPolicy::Mode::Auto:
        e.enabled = e.calledFor;
        break;
    }
    if (!e.calledFor) head.push_back(none);
    e.reasons.insert(e.reasons.begin(), head.begin(), head.end());
}

} // namespace

const char* effectModeName(EffectPolicy::Mode m)
{
    switch (m) {
    case EffectPolicy::Mode::Auto:
        return "auto";
    case EffectPolicy::Mode::Off:
        return "off";
    case EffectPolicy::Mode::On:
        return "on";
    }
    return "auto";
}

EffectReport analyseEffects(const Scene& s, const EffectPolicy& p)
{
    EffectReport r;
    r.shadows.name = "shadows";
    r.reflections.name = "reflections";
    r.refractions.name = "refractions";
    r.ao.name = "ao";

    const size_t nMat = s.materials.size();
    // Triangles per material: a material no triangle uses can never be hit.
    std::vector<uint64_t> uses(nMat, 0);
    for (size_t t = 0; t < s.triangles.size(); ++t) {
        // Scene::validate rejects a bad index; a scene not yet validated must not
        // make the analysis read out of bounds, so such a triangle counts for nothing.
        const uint32_t m = t < s.triMaterial.size() ? s.triMaterial[t] : 0;
        if (m < nMat) ++uses[m];
    }

    // Shadows: punctual lights and emissive geometry.
    {
        ReasonList lights(r.shadows.reasons, "lights");
        for (size_t i = 0; i < s.lights.size(); ++i) {
            const Light& l = s.lights[i];
            const std::string type = lightTypeName(l.type);
            r.punctualLights.push_back((l.name.empty() ? "#" + std::to_string(i) : l.name) + " (" + type + ")");
            lights.add(quoted(l.name, "light", i) + " (" + type + ")");
        }
    }
    {
        ReasonList emitters(r.shadows.reasons, "emissive materials");
        for (size_t m = 0; m < nMat; ++m) {
            const Material& mat = s.materials[m];
            if (uses[m] == 0 || !emits(mat)) continue;
            r.emissiveMaterials.push_back(uint32_t(m));
            r.emissiveTriangles += uses[m];
            emitters.add(quoted(mat.name, "material", m) + " emissive (" + num("%.3g", mat.emissive.x) + ", " +
                         num("%.3g", mat.emissive.y) + ", " + num("%.3g", mat.emissive.z) + ") x " +
                         num("%.3g", mat.emissiveStrength) + " on " + triangleWord(uses[m]) + " (area light)");
        }
    }
    r.shadows.calledFor = !s.lights.empty() || r.emissiveTriangles > 0;
    r.shadows.triangles = r.emissiveTriangles;
    applyMode(r.shadows, p.shadows, "effects.shadows",
              "the scene has no light (no KHR_lights_punctual light, no emissive triangle)");

    // Reflections.
    std::vector<uint8_t> reflectCalls(nMat, 0), refractCalls(nMat, 0);
    {
        ReasonList list(r.reflections.reasons, "reflective materials");
        for (size_t m = 0; m < nMat; ++m) {
            const Material& mat = s.materials[m];
            if (uses[m] == 0) continue;
            std::string why;
            if (reflectsByMetallic(mat, p))
                why = "metallic " + num("%.2f", mat.metallic) + " >= " + num("%.2f", p.metallicThreshold) +
                      " and roughness " + num("%.2f", mat.roughness) + " <= " + num("%.2f", p.mirrorMaxRoughness);
            else if (reflectsBySpecular(mat, p))
                why = "specular " + num("%.2f", mat.specular) + " > " + num("%.2f", p.specularThreshold) +
                      " and roughness " + num("%.2f", mat.roughness) + " <= " + num("%.2f", p.specularMaxRoughness);
            if (why.empty() && metallic(mat, p)) // said, so a metal that reflects nothing is no surprise
                list.add(quoted(mat.name, "material", m) + " metallic " + num("%.2f", mat.metallic) + " is rough (" +
                         num("%.2f", mat.roughness) + " > " + num("%.2f", p.mirrorMaxRoughness) +
                         "): glossy, no mirror ray, on " + triangleWord(uses[m]));
            if (why.empty()) continue;
            reflectCalls[m] = 1;
            r.reflectiveMaterials.push_back(uint32_t(m));
            r.reflections.triangles += uses[m];
            list.add(quoted(mat.name, "material", m) + " " + why + " on " + triangleWord(uses[m]));
        }
    }
    r.reflections.calledFor = !r.reflectiveMaterials.empty();
    applyMode(r.reflections, p.reflections, "effects.reflections",
              "no used material has metallic >= " + num("%.2f", p.metallicThreshold) +
                  " with roughness <= " + num("%.2f", p.mirrorMaxRoughness) + ", or specular > " +
                  num("%.2f", p.specularThreshold) + " with roughness <= " + num("%.2f", p.specularMaxRoughness));

    // Refractions.
    {
        ReasonList list(r.refractions.reasons, "transmissive materials");
        for (size_t m = 0; m < nMat; ++m) {
            const Material& mat = s.materials[m];
            if (uses[m] == 0 || !refracts(mat)) continue;
            refractCalls[m] = 1;
            r.refractiveMaterials.push_back(uint32_t(m));
            r.refractions.triangles += uses[m];
            list.add(quoted(mat.name, "material", m) + " transmission " + num("%.2f", mat.transmission) + " (ior " +
                     num("%.3g", mat.ior) + ") on " + triangleWord(uses[m]));
        }
    }
    r.refractions.calledFor = !r.refractiveMaterials.empty();
    applyMode(r.refractions, p.refractions, "effects.refractions", "no used material has transmission > 0");

    // Secondary bounces need depth; without it the effects would be queues with no rays.
    if (p.maxDepth <= 0)
        for (EffectReport::Effect* e : {&r.reflections, &r.refractions})
            if (e->enabled) {
                e->enabled = false;
                e->reasons.push_back("disabled: effects.max_depth = 0 leaves no bounce");
            }

    // Per-material flags after the policy. A forced effect no material calls for
    // applies everywhere, so forcing it always produces rays.
    auto flags = [nMat](const EffectReport::Effect& e, const std::vector<uint8_t>& calls) {
        if (!e.enabled) return std::vector<uint8_t>(nMat, 0);
        if (e.calledFor) return calls;
        return std::vector<uint8_t>(nMat, 1);
    };
    r.materialReflects = flags(r.reflections, reflectCalls);
    r.materialRefracts = flags(r.refractions, refractCalls);
    if (r.reflections.enabled && !r.reflections.calledFor)
        r.reflections.reasons.push_back("every material spawns reflection rays");
    if (r.refractions.enabled && !r.refractions.calledFor)
        r.refractions.reasons.push_back("every material spawns refraction rays");

    // Ambient occlusion: a rendering choice, never a property of the scene.
    r.ao.calledFor = false;
    r.ao.triangles = s.triangles.size();
    r.ao.mode = effectModeName(p.ao);
    r.ao.enabled = p.ao == EffectPolicy::Mode::On;
    if (r.ao.enabled)
        r.ao.reasons.push_back("requested by config (effects.ao = on): " + std::to_string(p.aoRays) +
                               " rays per primary hit");
    else
        r.ao.reasons.push_back(std::string("off unless effects.ao = on (effects.ao = ") + r.ao.mode + ")");
    return r;
}

} // namespace grug
