// Sutherland–Hodgman clipping of one triangle against an axis-aligned box.
// The clip planes are the box faces pushed out by a small tolerance (see Clip.h), so a
// triangle that exactly touches a face survives even when rounding would put the touching
// point a hair outside; the result is clamped back into the box.
#include "accel/Clip.h"

#include <cmath>

namespace grug {

namespace {

// A triangle clipped by 6 planes has at most 3 + 6 vertices; each plane adds at most one.
constexpr int kMaxPolyVerts = 10;

struct Poly {
    glm::dvec3 v[kMaxPolyVerts];
    int n = 0;
};

double maxAbs(const glm::dvec3& p)
{
    return std::max(std::fabs(p.x), std::max(std::fabs(p.y), std::fabs(p.z)));
}

double maxAbsFinite(const glm::dvec3& p)
{
    double m = 0;
    for (int k = 0; k < 3; ++k)
        if (std::isfinite(p[k])) m = std::max(m, std::fabs(p[k]));
    return m;
}

// Keeps the part of `in` where sign * (p[axis] - plane) >= 0. Each vertex's distance is
// computed once and carried to the next edge, and the wrap-around is a compare, not a
// division: the same arithmetic as the plain loop, so the same bits.
void clipPlane(const Poly& in, Poly& out, int axis, double plane, double sign)
{
    out.n = 0;
    const int n = in.n;
    if (n == 0) return;
    double dp = sign * (in.v[0][axis] - plane);
    for (int i = 0; i < n; ++i) {
        const glm::dvec3& p = in.v[i];
        const glm::dvec3& q = in.v[i + 1 == n ? 0 : i + 1];
        const double dq = sign * (q[axis] - plane);
        if (dp >= 0) out.v[out.n++] = p;
        if ((dp >= 0) != (dq >= 0)) {
            double t = dp / (dp - dq);
            glm::dvec3 x = p + t * (q - p);
            x[axis] = plane; // exactly on the plane, whatever the rounding of t
            out.v[out.n++] = x;
        }
        dp = dq;
    }
}

} // namespace

AabbD clipTriangleBounds(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, const AabbD& box)
{
    if (box.empty()) return {};
    AabbD tb;
    tb.extend(a);
    tb.extend(b);
    tb.extend(c);
    if (glm::all(glm::greaterThanEqual(tb.lo, box.lo)) && glm::all(glm::lessThanEqual(tb.hi, box.hi))) return tb;

    double scale = std::max(std::max(maxAbs(a), maxAbs(b)), maxAbs(c));
    scale = std::max(scale, std::max(maxAbsFinite(box.lo), maxAbsFinite(box.hi)));
    const double eps = kClipTolerance * scale;
    const glm::dvec3 glo = box.lo - eps;
    const glm::dvec3 ghi = box.hi + eps;
    for (int k = 0; k < 3; ++k)
        if (tb.lo[k] > ghi[k] || tb.hi[k] < glo[k]) return {};

    Poly bufs[2];
    bufs[0].v[0] = a;
    bufs[0].v[1] = b;
    bufs[0].v[2] = c;
    bufs[0].n = 3;
    int cur = 0;
    for (int k = 0; k < 3; ++k) {
        // Planes the triangle's bounds already satisfy cannot cut anything: skip them.
        if (tb.lo[k] < glo[k]) {
            clipPlane(bufs[cur], bufs[cur ^ 1], k, glo[k], 1.0);
            cur ^= 1;
            if (bufs[cur].n == 0) return {};
        }
        if (tb.hi[k] > ghi[k]) {
            clipPlane(bufs[cur], bufs[cur ^ 1], k, ghi[k], -1.0);
            cur ^= 1;
            if (bufs[cur].n == 0) return {};
        }
    }

    AabbD r;
    for (int i = 0; i < bufs[cur].n; ++i) r.extend(bufs[cur].v[i]);
    // Interpolated vertices can be an ulp short of the true extreme: widen by the
    // tolerance, then clamp both ends into the box so the result is never empty.
    r.lo = glm::clamp(r.lo - eps, box.lo, box.hi);
    r.hi = glm::clamp(r.hi + eps, box.lo, box.hi);
    return r;
}

} // namespace grug
