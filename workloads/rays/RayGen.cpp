#include "rays/RayGen.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "geometry/Error.h"

namespace grug {

Camera autoFrame(const Aabb& bounds, float aspect)
{
    Camera c;
    c.name = "auto";
    c.yfov = 0.8f;
    const glm::vec3 lo = bounds.empty() ? glm::vec3(-1) : bounds.lo;
    const glm::vec3 hi = bounds.empty() ? glm::vec3(1) : bounds.hi;
    const glm::vec3 centre = 0.5f * (lo + hi);
    const glm::vec3 from = glm::normalize(glm::vec3(0.55f, 0.45f, 1.0f));
    c.forward = -from;
    c.up = glm::normalize(glm::vec3(0, 1, 0) - c.forward * glm::dot(c.forward, glm::vec3(0, 1, 0)));
    const glm::vec3 right = glm::normalize(glm::cross(c.forward, c.up));
    const float th = std::tan(0.5f * c.yfov);
    const float tw = th * (aspect > 0.0f ? aspect : 1.0f);
    float dist = 0.0f;
    for (int i = 0; i < 8; ++i) {
        const glm::vec3 p((i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z);
        const glm::vec3 v = p - centre;
        const float z = glm::dot(v, c.forward);
        dist = std::max(dist, std::abs(glm::dot(v, c.up)) / th - z);
        dist = std::max(dist, std::abs(glm::dot(v, right)) / tw - z);
    }
    if (!(dist > 0.0f)) dist = 1.0f;
    c.eye = centre - c.forward * (dist * 1.02f);
    return c;
}

Camera chooseCamera(const Scene& scene, const std::string& name, float aspect)
{
    if (name.empty()) return scene.cameras.empty() ? autoFrame(scene.bounds(), aspect) : scene.cameras.front();
    for (const auto& c : scene.cameras)
        if (c.name == name) return c;
    std::string known;
    for (const auto& c : scene.cameras) known += (known.empty() ? "" : ", ") + c.name;
    throw InputError("scene " + scene.name + ": no camera named '" + name + "' (cameras: " +
                     (known.empty() ? "none" : known) + ")");
}

std::vector<Ray> primaryRays(const Camera& cam, int width, int height)
{
    std::vector<Ray> rays;
    rays.reserve(size_t(width) * size_t(height));
    const float aspect = cam.aspect > 0.0f ? cam.aspect : float(width) / float(height);
    const float th = std::tan(0.5f * cam.yfov);
    const glm::vec3 right = glm::normalize(glm::cross(cam.forward, cam.up));
    const glm::vec3 up = glm::cross(right, cam.forward);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const float sx = (2.0f * (float(x) + 0.5f) / float(width) - 1.0f) * th * aspect;
            const float sy = (1.0f - 2.0f * (float(y) + 0.5f) / float(height)) * th;
            Ray r;
            r.o = cam.eye;
            r.d = glm::normalize(cam.forward + sx * right + sy * up);
            r.tmin = 0.0f;
            r.tmax = std::numeric_limits<float>::infinity();
            rays.push_back(r);
        }
    return rays;
}

std::vector<Ray> readRaysCsv(const std::string& path)
{
    std::ifstream f(path);
    if (!f) throw InputError(path + ": cannot open ray file");
    std::string line;
    if (!std::getline(f, line)) throw InputError(path + ":1: empty ray file (expected a header)");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line != "ox,oy,oz,dx,dy,dz,tmin,tmax")
        throw InputError(path + ":1: header must be 'ox,oy,oz,dx,dy,dz,tmin,tmax', got '" + line + "'");
    std::vector<Ray> rays;
    size_t lineNo = 1;
    while (std::getline(f, line)) {
        ++lineNo;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty()) continue;
        float v[8];
        const char* p = line.c_str();
        for (int i = 0; i < 8; ++i) {
            char* end = nullptr;
            errno = 0;
            v[i] = std::strtof(p, &end);
            // ERANGE on underflow is fine (denormals are test cases); overflow gives inf.
            if (end == p)
                throw InputError(path + ":" + std::to_string(lineNo) + ": field " + std::to_string(i + 1) +
                                 " is not a number: '" + line + "'");
            p = end;
            while (*p == ' ' || *p == '\t') ++p;
            if (i < 7) {
                if (*p != ',')
                    throw InputError(path + ":" + std::to_string(lineNo) + ": expected 8 comma-separated values");
                ++p;
            }
        }
        if (*p != '\0')
            throw InputError(path + ":" + std::to_string(lineNo) + ": trailing characters after 8 values");
        Ray r;
        r.o = {v[0], v[1], v[2]};
        r.d = {v[3], v[4], v[5]};
        r.tmin = v[6];
        r.tmax = v[7];
        rays.push_back(r);
    }
    return rays;
}

std::string hitsCsv(const std::vector<Hit>& hits)
{
    std::string out = "ray,prim,t\n";
    char buf[64];
    for (size_t i = 0; i < hits.size(); ++i) {
        if (hits[i].valid())
            std::snprintf(buf, sizeof buf, "%zu,%d,%.9g\n", i, hits[i].prim, double(hits[i].t));
        else
            std::snprintf(buf, sizeof buf, "%zu,-1,inf\n", i);
        out += buf;
    }
    return out;
}

} // namespace grug
