#include "SceneSource.h"

#include "procedural/Procedural.h"
#include "scene/GltfLoader.h"

namespace grug {

Scene loadSceneSpec(const std::string& spec, const std::string& cameraName)
{
    if (spec.empty()) return makeDefaultScene();
    if (isProceduralSpec(spec)) return makeProcedural(spec);
    LoadOptions opt;
    opt.cameraName = cameraName;
    return loadGltf(spec, opt);
}

} // namespace grug
