// Ray workloads: primary rays from a camera, and rays read from / hits written to CSV.
#pragma once

#include <cstdint>
#include <fstream>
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
// The rays of pixels first .. first + count - 1 of that frame (the same values), into `out`.
void primaryRays(const Camera& cam, int width, int height, uint64_t first, size_t count, std::vector<Ray>& out);

// RAYS.csv: header "ox,oy,oz,dx,dy,dz,tmin,tmax", then one ray per line (world space).
// Values are C-locale floats; inf and nan are accepted (they make the ray invalid or
// unbounded as usual). Errors name file:line.
std::vector<Ray> readRaysCsv(const std::string& path);

// The same file read one ray at a time, for runs that stream their rays.
class RaysCsvReader {
public:
    explicit RaysCsvReader(const std::string& path); // opens it and checks the header
    // The next ray; false at the end of the file. Errors name file:line.
    bool next(Ray& r);

private:
    std::string m_path;
    std::ifstream m_in;
    std::string m_line;
    size_t m_lineNo = 1;
};

// The number of rays (non-empty lines after the header) of a RAYS.csv file, counted
// without parsing them: for memory estimates before a run. Throws InputError when the
// file cannot be opened.
uint64_t countRaysCsv(const std::string& path);

// HITS.csv: header "ray,prim,t" in ray order; a miss is "-1,inf". Floats are printed
// with 9 significant digits, which round-trips a float exactly.
std::string hitsCsv(const std::vector<Hit>& hits);
// One line of it ("ray,prim,t\n") into buf; returns its length.
int hitsCsvLine(char (&buf)[64], uint64_t ray, const Hit& hit);

} // namespace grug
