#include "KdTraversal.h"

#include "TraversalMath.h"

namespace grug {

void KdTraversal::start(const Ray& given, Query q)
{
    const Ray ray = canonicalRay(given); // the ray the triangle test sees
    m_best = Hit{};
    m_done = true;
    if (!rayIsValid(ray)) return;
    m_ray.init(ray, q, m_cfg.sceneBox);
    float t0 = ray.tmin, t1 = ray.tmax;
    if (!clipToBox(ray.o, ray.d, m_ray.invD, m_cfg.sceneBox, m_ray.boxSlack, t0, t1)) return;
    m_done = false;
    m_walker.begin(m_cfg.refs, 0, t0, t1);
}

void KdTraversal::supply(const uint8_t* data)
{
    m_walker.supply(data, m_ray, m_best, m_ops);
    m_done = m_walker.finished();
}

} // namespace grug
