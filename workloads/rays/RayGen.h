// Ray workloads: primary rays from a camera, and rays read from / hits written to CSV.
#pragma once

#include <string>
#include <vector>

#include "geometry/Ray.h"
#include "geometry/Scene.h"

namespace grug {

// The scene's camera by name (empty: the first one), or an automatic frame of the
// scene bounds when the scene has none. Throws InputError for an unknown name.
Camera chooseCamera(const Scene& scene, const std::string& name, float aspect = 1.0f);
// A three-quarter view from +z, slightly above, just close enough that all eight box
// corners fit the frame at the given aspect ratio.
Camera autoFrame(const Aabb& bounds, float aspect);

// One ray per pixel through the pixel centre, row-major, y = 0 is the top row.
std::vector<Ray> primaryRays(const Camera& cam, int width, int height);

// RAYS.csv: header "ox,oy,oz,dx,dy,dz,tmin,tmax", then one ray per line (world space).
// Values are C-locale floats; inf and nan are accepted (they make the ray invalid or
// unbounded as usual). Errors name file:line.
std::vector<Ray> readRaysCsv(const std::string& path);
// HITS.csv: header "ray,prim,t" in ray order; a miss is "-1,inf". Floats are printed
// with 9 significant digits, which round-trips a float exactly.
std::string hitsCsv(const std::vector<Hit>& hits);

} // namespace grug
