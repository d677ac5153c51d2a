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
    throw InputError("scene " + scene.name + ": no camera named '" + name +
                     "' (cameras: " + (known.empty() ? "none" : known) + ")");
}

std::vector<Ray> primaryRays(const Camera& cam, int width, int height)
{
    std::vector<Ray> rays;
    primaryRays(cam, width, height, 0, size_t(width) * size_t(height), rays);
    return rays;
}

void primaryRays(const Camera& cam, int width, int height, uint64_t first, size_t count, std::vector<Ray>& out)
{
    out.clear();
    out.reserve(count);
    const float aspect = cam.aspect > 0.0f ? cam.aspect : float(width) / float(height);
    const float th = std::tan(0.5f * cam.yfov);
    const glm::vec3 right = glm::normalize(glm::cross(cam.forward, cam.up));
    const glm::vec3 up = glm::cross(right, cam.forward);
    for (uint64_t i = first; i < first + count; ++i) {
        const int x = int(i % uint64_t(width)), y = int(i / uint64_t(width));
        const float sx = (2.0f * (float(x) + 0.5f) / float(width) - 1.0f) * th * aspect;
        const float sy = (1.0f - 2.0f * (float(y) + 0.5f) / float(height)) * th;
        Ray r;
        r.o = cam.eye;
        r.d = glm::normalize(cam.forward + sx * right + sy * up);
        r.tmin = 0.0f;
        r.tmax = std::numeric_limits<float>::infinity();
        out.push_back(r);
    }
}

RaysCsvReader::RaysCsvReader(const std::string& path) : m_path(path), m_in(path)
{
    if (!m_in) throw InputError(path + ": cannot open ray file");
    if (!std::getline(m_in, m_line)) throw InputError(path + ":1: empty ray file (expected a header)");
    if (!m_line.empty() && m_line.back() == '\r') m_line.pop_back();
    if (m_line != "ox,oy,oz,dx,dy,dz,tmin,tmax")
        throw InputError(path + ":1: header must be 'ox,oy,oz,dx,dy,dz,tmin,tmax', got '" + m_line + "'");
}

bool RaysCsvReader::next(Ray& r)
{
    while (std::getline(m_in, m_line)) {
        ++m_lineNo;
        if (!m_line.empty() && m_line.back() == '\r') m_line.pop_back();
        if (m_line.empty()) continue;
        const std::string at = m_path + ":" + std::to_string(m_lineNo);
        float v[8];
        const char* p = m_line.c_str();
        for (int i = 0; i < 8; ++i) {
            char* end = nullptr;
            errno = 0;
            v[i] = std::strtof(p, &end);
            // ERANGE on underflow is fine (denormals are test cases); overflow gives inf.
            if (end == p)
                throw InputError(at + ": field " + std::to_string(i + 1) + " is not a number: '" + m_line + "'");
            p = end;
            while (*p == ' ' || *p == '\t') ++p;
            if (i < 7) {
                if (*p != ',') throw InputError(at + ": expected 8 comma-separated values");
                ++p;
            }
        }
        if (*p != '\0') throw InputError(at + ": trailing characters after 8 values");
        r.o = {v[0], v[1], v[2]};
        r.d = {v[3], v[4], v[5]};
        r.tmin = v[6];
        r.tmax = v[7];
        return true;
    }
    return false;
}

std::vector<Ray> readRaysCsv(const std::string& path)
{
    RaysCsvReader reader(path);
    std::vector<Ray> rays;
    Ray r;
    while (reader.next(r)) rays.push_back(r);
    return rays;
}

uint64_t countRaysCsv(const std::string& path)
{
    std::ifstream f(path, std::ios::binary);
    if (!f) throw InputError(path + ": cannot open ray file");
    std::vector<char> buf(1 << 20);
    uint64_t lines = 0;
    bool content = false, header = true; // the first line is the header, whatever it holds
    while (f.read(buf.data(), std::streamsize(buf.size())) || f.gcount() > 0) {
        const std::streamsize n = f.gcount();
        for (std::streamsize i = 0; i < n; ++i) {
            const char c = buf[size_t(i)];
            if (c == '\n') {
                if (content && !header) ++lines;
                header = false;
                content = false;
            } else if (c != '\r') {
                content = true;
            }
        }
    }
    if (content && !header) ++lines;
    return lines;
}

int hitsCsvLine(char (&buf)[64], uint64_t ray, const Hit& hit)
{
    const unsigned long long i = ray;
    if (hit.valid()) return std::snprintf(buf, sizeof buf, "%llu,%d,%.9g\n", i, hit.prim, double(hit.t));
    return std::snprintf(buf, sizeof buf, "%llu,-1,inf\n", i);
}

std::string hitsCsv(const std::vector<Hit>& hits)
{
    std::string out = "ray,prim,t\n";
    char buf[64];
    for (size_t i = 0; i < hits.size(); ++i) out.append(buf, size_t(hitsCsvLine(buf, i, hits[i])));
    return out;
}

} // namespace grug
