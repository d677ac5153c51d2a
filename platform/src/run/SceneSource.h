// Where a run's scene comes from: a glTF file, a procedural spec ("proc:..."),
// or nothing at all, which means the embedded default scene.
#pragma once

#include <string>

#include "geometry/Scene.h"

namespace grug {

struct SceneSource {
    std::string spec;     // as given; empty for the default
    std::string resolved; // "proc:default", a spec, or the file path
};

Scene loadSceneSpec(const std::string& spec, const std::string& cameraName = "");

} // namespace grug
