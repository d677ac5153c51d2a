// `grugsim scene info`. The text table is rendered from the JSON, so the two can
// never disagree.
#include "SceneInfo.h"

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include "AtomicFile.h"
#include "Config.h"
#include "SceneSource.h"
#include "geometry/Hash.h"

namespace grug {

namespace {

using nlohmann::json;

json vec3(const glm::vec3& v)
{
    return json::array({v.x, v.y, v.z});
}

json materialList(const Scene& s, const std::vector<uint32_t>& ids)
{
    json a = json::array();
    for (uint32_t m : ids) a.push_back({{"index", m}, {"name", s.materials[m].name}});
    return a;
}

std::string g4(double v)
{
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.4g", v);
    return buf;
}

std::string vecText(const json& a)
{
    return "(" + g4(a[0].get<double>()) + ", " + g4(a[1].get<double>()) + ", " + g4(a[2].get<double>()) + ")";
}

// A float as the decimal a person wrote (0.2, not 0.200000003): through the
// shortest text that round-trips a float.
double tidy(float v)
{
    char buf[32];
    for (int digits = 1; digits <= 9; ++digits) {
        std::snprintf(buf, sizeof buf, "%.*g", digits, double(v));
        if (std::strtof(buf, nullptr) == v) break;
    }
    return std::strtod(buf, nullptr);
}

std::string pad(const std::string& s, size_t w)
{
    return s.size() >= w ? s + " " : s + std::string(w - s.size(), ' ');
}

} // namespace

EffectPolicy effectPolicyFrom(const EffectsParams& e)
{
    EffectPolicy p;
    p.shadows = e.shadows;
    p.reflections = e.reflections;
    p.refractions = e.refractions;
    p.ao = e.ao;
    p.metallicThreshold = float(e.metallicThreshold);
    p.mirrorMaxRoughness = float(e.mirrorMaxRoughness);
    p.maxDepth = e.maxDepth;
    p.aoRays = e.aoRays;
    p.areaLightSamples = e.areaLightSamples;
    return p;
}

json effectReportJson(const EffectReport& r)
{
    json effects = json::object();
    for (const EffectReport::Effect* e : {&r.shadows, &r.reflections, &r.refractions, &r.ao})
        effects[e->name] = {{"called_for", e->calledFor},
                            {"enabled", e->enabled},
                            {"mode", e->mode},
                            {"triangles", e->triangles},
                            {"reasons", e->reasons}};
    return effects;
}

json sceneInfoJson(const Scene& s, const std::string& source, const EffectPolicy& p, const EffectReport& r)
{
    json j;
    j["source"] = source;
    j["name"] = s.name;
    j["content_hash"] = hex64(s.contentHash());
    j["triangles"] = s.triangles.size();
    j["vertices"] = s.positions.size();
    j["materials"] = s.materials.size();
    j["has_normals"] = !s.normals.empty();
    const Aabb b = s.bounds();
    if (b.empty())
        j["bounds"] = nullptr;
    else
        j["bounds"] = {{"lo", vec3(b.lo)}, {"hi", vec3(b.hi)}};
    json cams = json::array();
    for (const Camera& c : s.cameras)
        cams.push_back({{"name", c.name},
                        {"eye", vec3(c.eye)},
                        {"forward", vec3(c.forward)},
                        {"up", vec3(c.up)},
                        {"yfov_deg", double(c.yfov) * 180.0 / 3.14159265358979}});
    j["cameras"] = cams;
    json lights = json::array();
    for (const Light& l : s.lights) {
        json lj = {
            {"name", l.name}, {"type", lightTypeName(l.type)}, {"color", vec3(l.color)}, {"intensity", l.intensity}};
        if (l.type != LightType::Directional) lj["position"] = vec3(l.position);
        if (l.type != LightType::Point) lj["direction"] = vec3(l.direction);
        lights.push_back(lj);
    }
    j["lights"] = lights;
    j["warnings"] = s.warnings;
    j["policy"] = {{"shadows", effectModeName(p.shadows)},
                   {"reflections", effectModeName(p.reflections)},
                   {"refractions", effectModeName(p.refractions)},
                   {"ao", effectModeName(p.ao)},
                   {"metallic_threshold", tidy(p.metallicThreshold)},
                   {"mirror_max_roughness", tidy(p.mirrorMaxRoughness)},
                   {"specular_threshold", tidy(p.specularThreshold)},
                   {"specular_max_roughness", tidy(p.specularMaxRoughness)},
                   {"max_depth", p.maxDepth},
                   {"ao_rays", p.aoRays},
                   {"area_light_samples", p.areaLightSamples}};
    j["effects"] = effectReportJson(r);
    j["punctual_lights"] = r.punctualLights;
    j["emissive_triangles"] = r.emissiveTriangles;
    j["emissive_materials"] = materialList(s, r.emissiveMaterials);
    j["reflective_materials"] = materialList(s, r.reflectiveMaterials);
    j["refractive_materials"] = materialList(s, r.refractiveMaterials);
    return j;
}

std::string sceneInfoText(const json& j)
{
    std::ostringstream os;
    const size_t w = 12;
    os << pad("scene", w) << j["name"].get<std::string>() << "  (" << j["source"].get<std::string>() << ")\n";
    os << pad("triangles", w) << j["triangles"].get<uint64_t>() << "\n";
    os << pad("vertices", w) << j["vertices"].get<uint64_t>() << (j["has_normals"].get<bool>() ? "" : " (no normals)")
       << "\n";
    os << pad("materials", w) << j["materials"].get<uint64_t>() << "\n";
    if (j["bounds"].is_null())
        os << pad("bounds", w) << "empty\n";
    else
        os << pad("bounds", w) << vecText(j["bounds"]["lo"]) << " .. " << vecText(j["bounds"]["hi"]) << "\n";
    if (j["cameras"].empty()) os << pad("cameras", w) << "none (framed automatically)\n";
    for (size_t i = 0; i < j["cameras"].size(); ++i) {
        const json& c = j["cameras"][i];
        const std::string name = c["name"].get<std::string>();
        os << pad(i == 0 ? "cameras" : "", w) << (name.empty() ? "#" + std::to_string(i) : "'" + name + "'") << " eye "
           << vecText(c["eye"]) << " forward " << vecText(c["forward"]) << " yfov " << g4(c["yfov_deg"].get<double>())
           << " deg" << (i == 0 ? " (selected)" : "") << "\n";
    }
    os << pad("lights", w) << j["punctual_lights"].size() << " punctual";
    for (size_t i = 0; i < j["punctual_lights"].size(); ++i)
        os << (i == 0 ? ": " : ", ") << j["punctual_lights"][i].get<std::string>();
    os << "; " << j["emissive_triangles"].get<uint64_t>() << " emissive triangles\n";
    for (const auto& wmsg : j["warnings"]) os << pad("warning", w) << wmsg.get<std::string>() << "\n";
    os << pad("hash", w) << j["content_hash"].get<std::string>() << "\n\n";

    os << pad("effect", 13) << pad("called for", 12) << pad("enabled", 9) << pad("mode", 6) << "triangles\n";
    for (const char* name : {"shadows", "reflections", "refractions", "ao"}) {
        const json& e = j["effects"][name];
        os << pad(name, 13) << pad(e["called_for"].get<bool>() ? "yes" : "no", 12)
           << pad(e["enabled"].get<bool>() ? "yes" : "no", 9) << pad(e["mode"].get<std::string>(), 6)
           << e["triangles"].get<uint64_t>() << "\n";
        for (const auto& reason : e["reasons"]) os << "    - " << reason.get<std::string>() << "\n";
    }
    return os.str();
}

int sceneInfoCommand(const SceneInfoOptions& opt)
{
    // The same config machinery as `run`: any valid key is accepted (a shared
    // experiment file works as is), a misspelt one is an error.
    Config cfg;
    if (!opt.configFile.empty()) cfg.load(opt.configFile);
    for (const auto& s : opt.sets) cfg.setAssignment(s);
    const Params p = Params::fromConfig(cfg);
    cfg.checkAllRead();

    const std::string spec = opt.scene.empty() ? p.workload.scene : opt.scene;
    const std::string source = spec.empty() ? "proc:default" : spec;
    const Scene scene = loadSceneSpec(spec, p.workload.camera);
    scene.validate(source);

    const EffectPolicy policy = effectPolicyFrom(p.effects);
    const EffectReport report = analyseEffects(scene, policy);
    const json j = sceneInfoJson(scene, source, policy, report);
    if (!opt.jsonOut.empty()) writeFileAtomic(opt.jsonOut, j.dump(2) + "\n");
    std::cout << sceneInfoText(j);
    return 0;
}

} // namespace grug
