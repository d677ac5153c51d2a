#include "KdWalker.h"

#include "TraversalMath.h"
#include "geometry/Error.h"

namespace grug {

void RayCtx::init(const Ray& r, Query q, const Aabb& sceneBox)
{
    ray = r;
    query = q;
    pre = precompute(r);
    invD = glm::vec3(1.0f) / r.d;
    tScale = rayTScale(r.o, r.d, sceneBox);
    boxSlack = kPlaneEps * tScale;
}

void KdWalker::begin(const KdTreeRefs& refs, uint32_t root, float tn, float tf)
{
    m_refs = refs;
    m_sp = 0;
    m_tn = tn;
    m_tf = tf;
    fetchNode(root);
}

void KdWalker::fetchNode(uint32_t node)
{
    m_node = node;
    m_state = State::FetchNode;
    m_req = {m_refs.nodeBase + uint64_t(node) * kKdNodeBytes, kKdNodeBytes, m_refs.nodeRegion};
}

void KdWalker::requestListChunk()
{
    m_chunkSize = std::min(m_leafLeft, kLeafChunk);
    m_chunkPos = 0;
    m_state = State::FetchList;
    m_req = {m_refs.leafBase + uint64_t(m_leafOffset) * kLeafIndexBytes, m_chunkSize * kLeafIndexBytes,
             m_refs.leafRegion};
}

void KdWalker::requestTri(uint32_t prim)
{
    m_state = State::FetchTri;
    m_req = {m_refs.triBase + uint64_t(prim) * kTriangleBytes, kTriangleBytes, Region::Triangles};
}

void KdWalker::supply(const uint8_t* data, const RayCtx& ray, Hit& best, OpCounts& ops)
{
    switch (m_state) {
    case State::FetchNode: {
        KdNode n;
        n.word0 = loadU32(data);
        n.word1 = loadU32(data + 4);
        ++ops.nodeVisits;
        if (n.isLeaf()) {
            ++ops.leafVisits;
            const uint32_t count = n.primCount();
            if (count == 0) return pop(ray, best, ops);
            if (count == 1) {
                m_leafLeft = 0;
                m_chunk[0] = n.primOrOffset();
                m_chunkSize = 1;
                m_chunkPos = 0;
                return requestTri(m_chunk[0]);
            }
            m_leafOffset = n.primOrOffset();
            m_leafLeft = count;
            return requestListChunk();
        }
        const int a = n.axis();
        const float split = n.split();
        const float o = ray.ray.o[a];
        const float d = ray.ray.d[a];
        const bool belowFirst = o < split || (o == split && d <= 0.0f);
        const uint32_t below = m_node + 1, above = n.aboveChild();
        const uint32_t first = belowFirst ? below : above;
        const uint32_t second = belowFirst ? above : below;
        auto push = [&](uint32_t node, float tn, float tf) {
            GRUG_CHECK(m_sp < kKdStackDepth, "kd stack overflow (tree deeper than the stack)");
            m_stack[m_sp++] = {node, tn, tf};
            ++ops.pushes;
        };
        if (d == 0.0f) {
            // Parallel to the plane: only the side holding the origin, or both when on it.
            if (o == split) push(second, m_tn, m_tf);
            return fetchNode(first);
        }
        // The sign of tp is exact; only its magnitude is widened.
        const float tp = planeT(split, o, d, ray.invD[a]);
        if (!(tp > 0.0f)) return fetchNode(first); // moving away from (or starting on) the plane
        const float tpLo = widenDown(tp), tpHi = widenUp(tp);
        if (tpLo > m_tf) return fetchNode(first);
        if (tpHi < m_tn) return fetchNode(second);
        push(second, std::max(m_tn, tpLo), m_tf);
        m_tf = std::min(m_tf, tpHi);
        return fetchNode(first);
    }
    case State::FetchList:
        for (uint32_t i = 0; i < m_chunkSize; ++i) m_chunk[i] = loadU32(data + 4 * i);
        m_leafOffset += m_chunkSize;
        m_leafLeft -= m_chunkSize;
        return requestTri(m_chunk[0]);
    case State::FetchTri: {
        glm::vec3 v[3];
        for (int k = 0; k < 3; ++k)
            v[k] = {loadF32(data + 12 * k), loadF32(data + 12 * k + 4), loadF32(data + 12 * k + 8)};
        ++ops.triTests;
        float t, u, w;
        const int32_t prim = int32_t(m_chunk[m_chunkPos]);
        if (intersectTriangle(ray.pre, v[0], v[1], v[2], ray.ray.tmin, ray.ray.tmax, t, u, w) &&
            closer(t, prim, best)) {
            best = {prim, t, u, w};
        }
        ++m_chunkPos;
        return nextTriangleOrPop(ray, best, ops);
    }
    case State::Finished:
        GRUG_CHECK(false, "supply() on a finished walker");
    }
}

void KdWalker::nextTriangleOrPop(const RayCtx& ray, const Hit& best, OpCounts& ops)
{
    if (ray.query == Query::Any && best.valid()) {
        m_sp = 0;
        m_state = State::Finished;
        return;
    }
    if (m_chunkPos < m_chunkSize) return requestTri(m_chunk[m_chunkPos]);
    if (m_leafLeft > 0) return requestListChunk();
    pop(ray, best, ops);
}

void KdWalker::pop(const RayCtx& ray, const Hit& best, OpCounts& ops)
{
    if (m_sp == 0 || (best.valid() && ray.query == Query::Any)) {
        m_state = State::Finished;
        return;
    }
    const Entry e = m_stack[--m_sp];
    ++ops.pops;
    // Entries lie front to back: once the best hit is certainly before the nearest
    // pending node, nothing left can beat it.
    if (best.valid() && certainlyBefore(best.t, e.tn, ray.tScale)) {
        m_sp = 0;
        m_state = State::Finished;
        return;
    }
    m_tn = e.tn;
    m_tf = e.tf;
    fetchNode(e.node);
}

} // namespace grug
