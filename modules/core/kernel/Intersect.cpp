#include "Intersect.h"

#include <cmath>
#include <limits>
#include <utility>

namespace grug {

bool rayIsValid(const Ray& r)
{
    return rayFault(r) == RayFault::None;
}

RayFault rayFault(const Ray& r)
{
    auto nan3 = [](const glm::vec3& a) { return std::isnan(a.x) || std::isnan(a.y) || std::isnan(a.z); };
    auto finite3 = [](const glm::vec3& a) { return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z); };
    if (nan3(r.o) || nan3(r.d) || std::isnan(r.tmin) || std::isnan(r.tmax)) return RayFault::Nan;
    if (!finite3(r.o) || !finite3(r.d)) return RayFault::Infinite;
    if (r.d.x == 0.0f && r.d.y == 0.0f && r.d.z == 0.0f) return RayFault::ZeroDirection;
    // Rays go forwards: the traversals walk from the origin on, so a negative tmin
    // (hits behind the origin) is not a ray this model traces.
    if (r.tmin < 0.0f) return RayFault::NegativeTmin;
    if (r.tmin > r.tmax) return RayFault::TminAboveTmax;
    return RayFault::None;
}

const char* rayFaultName(RayFault f)
{
    switch (f) {
    case RayFault::None:
        return "none";
    case RayFault::Nan:
        return "nan";
    case RayFault::Infinite:
        return "infinite";
    case RayFault::ZeroDirection:
        return "zero_direction";
    case RayFault::NegativeTmin:
        return "negative_tmin";
    case RayFault::TminAboveTmax:
        return "tmin_above_tmax";
    }
    return "?";
}

namespace {
inline int majorAxis(const glm::vec3& d)
{
    const glm::vec3 ad = glm::abs(d);
    return (ad.x >= ad.y && ad.x >= ad.z) ? 0 : (ad.y >= ad.z ? 1 : 2);
}
} // namespace

Ray canonicalRay(const Ray& r)
{
    Ray c = r;
    const int kz = majorAxis(r.d);
    for (int a = 0; a < 3; ++a)
        if (a != kz && r.d[a] != 0.0f && r.d[a] / r.d[kz] == 0.0f) c.d[a] = std::copysign(0.0f, r.d[a]);
    return c;
}

RayPre precompute(const Ray& r)
{
    RayPre p;
    p.o = r.o;
    p.kz = majorAxis(r.d);
    p.kx = (p.kz + 1) % 3;
    p.ky = (p.kx + 1) % 3;
    if (r.d[p.kz] < 0.0f) std::swap(p.kx, p.ky); // keep the winding
    p.sx = r.d[p.kx] / r.d[p.kz];
    p.sy = r.d[p.ky] / r.d[p.kz];
    p.sz = 1.0f / r.d[p.kz];
    return p;
}

namespace {
// double -> float keeping the sign of values too small for a float: an edge
// function of -1e-50 is a near miss, not an exact edge hit.
inline float signedFloat(double x)
{
    const float f = float(x);
    return (f == 0.0f && x != 0.0) ? std::copysign(std::numeric_limits<float>::denorm_min(), float(x > 0 ? 1 : -1)) : f;
}
} // namespace

bool intersectTriangle(const RayPre& p, const glm::vec3& v0, const glm::vec3& v1, const glm::vec3& v2, float tmin,
                       float tmax, float& t, float& u, float& v)
{
    const glm::vec3 a = v0 - p.o;
    const glm::vec3 b = v1 - p.o;
    const glm::vec3 c = v2 - p.o;

    const float ax = a[p.kx] - p.sx * a[p.kz];
    const float ay = a[p.ky] - p.sy * a[p.kz];
    const float bx = b[p.kx] - p.sx * b[p.kz];
    const float by = b[p.ky] - p.sy * b[p.kz];
    const float cx = c[p.kx] - p.sx * c[p.kz];
    const float cy = c[p.ky] - p.sy * c[p.kz];

    float eu = cx * by - cy * bx;
    float ev = ax * cy - ay * cx;
    float ew = bx * ay - by * ax;

    if (eu == 0.0f || ev == 0.0f || ew == 0.0f) {
        // Exactly on an edge in float: decide in double so shared edges stay consistent.
        eu = signedFloat(double(cx) * double(by) - double(cy) * double(bx));
        ev = signedFloat(double(ax) * double(cy) - double(ay) * double(cx));
        ew = signedFloat(double(bx) * double(ay) - double(by) * double(ax));
        // A ray through a vertex of a zero-area triangle lands here with the third
        // edge function left as rounding noise: reject triangles whose exact cross
        // product (float inputs, double arithmetic) is zero.
        const glm::dvec3 e1 = glm::dvec3(v1) - glm::dvec3(v0), e2 = glm::dvec3(v2) - glm::dvec3(v0);
        const glm::dvec3 n = glm::cross(e1, e2);
        if (n.x == 0.0 && n.y == 0.0 && n.z == 0.0) return false;
    }

    if ((eu < 0.0f || ev < 0.0f || ew < 0.0f) && (eu > 0.0f || ev > 0.0f || ew > 0.0f)) return false;
    const float det = eu + ev + ew;
    if (det == 0.0f || !std::isfinite(det)) return false;

    const float az = p.sz * a[p.kz];
    const float bz = p.sz * b[p.kz];
    const float cz = p.sz * c[p.kz];
    const float tt = eu * az + ev * bz + ew * cz;

    const float rcp = 1.0f / det;
    const float th = tt * rcp;
    if (!(th >= tmin && th <= tmax) || !std::isfinite(th)) return false; // also rejects NaN, and inf from 1/det
    t = th;
    u = ev * rcp;
    v = ew * rcp;
    return true;
}

} // namespace grug
