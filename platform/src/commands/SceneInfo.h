// `grugsim scene info`: what a scene holds (counts, bounds, cameras, lights) and
// which ray effects it calls for under the effects.* config, as a table on stdout
// and optionally as JSON. The JSON pieces are reusable by the run's stats.json.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "Params.h"
#include "effects/EffectAnalysis.h"

namespace grug {

struct SceneInfoOptions {
    std::string scene;             // file or proc: spec; "" = the embedded default
    std::string configFile;        // optional experiment config (only effects.* and workload.camera matter)
    std::vector<std::string> sets; // --set key=value
    std::string jsonOut;           // "" = no JSON
};

// The analysis policy a run's effects.* keys describe.
EffectPolicy effectPolicyFrom(const EffectsParams& e);

nlohmann::json effectReportJson(const EffectReport& r);
// Everything `scene info` reports; `source` is the spec as given ("proc:default" for "").
nlohmann::json sceneInfoJson(const Scene& s, const std::string& source, const EffectPolicy& p, const EffectReport& r);
std::string sceneInfoText(const nlohmann::json& info);

// Returns the exit code; InputError (bad file, bad key) propagates to main (exit 2).
int sceneInfoCommand(const SceneInfoOptions& opt);

} // namespace grug
