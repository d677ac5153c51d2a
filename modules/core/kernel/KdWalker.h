// The kd-tree walk, written once as a resumable step machine. It is used by the
// stack kd-tree baseline (KdTraversal) and, per group, by the GrUG traversal.
//
// The walker never sees host data structures: it names the bytes it needs
// (request()), and decodes them when they are supplied. Front-to-back order with
// a stack of far children (Havran's TA_rec_B family; the pbrt formulation), with
// every culling decision widened conservatively (TraversalMath.h).
#pragma once

#include <array>
#include <cstdint>

#include "Intersect.h"
#include "MemPort.h"
#include "geometry/Aabb.h"
#include "geometry/Ray.h"

namespace grug {

// Where one tree lives in memory.
struct KdTreeRefs {
    uint64_t nodeBase = 0;
    uint64_t leafBase = 0;
    uint64_t triBase = 0;
    Region nodeRegion = Region::KdNodes;
    Region leafRegion = Region::KdLeafLists;
};

// Everything about the ray a walker needs, computed once per ray.
struct RayCtx {
    Ray ray;
    RayPre pre;
    glm::vec3 invD{0.0f};
    float tScale = 0.0f;
    float boxSlack = 0.0f; // absolute slack of box clips: kPlaneEps * tScale
    Query query = Query::Closest;

    void init(const Ray& r, Query q, const Aabb& sceneBox);
};

constexpr int kKdStackDepth = 64;
constexpr uint32_t kLeafChunk = 16; // triangle indices fetched per leaf-list request

class KdWalker {
public:
    // Starts a walk of the tree at `root` over the ray interval [tn, tf].
    void begin(const KdTreeRefs& refs, uint32_t root, float tn, float tf);
    bool finished() const { return m_state == State::Finished; }
    const MemRequest& request() const { return m_req; }
    // Consumes the bytes of request() and prepares the next request (or finishes).
    void supply(const uint8_t* data, const RayCtx& ray, Hit& best, OpCounts& ops);

private:
    enum class State : uint8_t { FetchNode, FetchList, FetchTri, Finished };
    struct Entry {
        uint32_t node;
        float tn, tf;
    };

    void fetchNode(uint32_t node);
    void nextTriangleOrPop(const RayCtx& ray, const Hit& best, OpCounts& ops);
    void pop(const RayCtx& ray, const Hit& best, OpCounts& ops);
    void requestListChunk();
    void requestTri(uint32_t prim);

    KdTreeRefs m_refs;
    MemRequest m_req;
    State m_state = State::Finished;
    uint32_t m_node = 0;
    float m_tn = 0, m_tf = 0;
    // Current leaf.
    uint32_t m_leafOffset = 0; // element offset of the next unread list entry
    uint32_t m_leafLeft = 0;   // list entries not yet fetched
    std::array<uint32_t, kLeafChunk> m_chunk{};
    uint32_t m_chunkSize = 0, m_chunkPos = 0;
    int m_sp = 0;
    std::array<Entry, kKdStackDepth> m_stack{};
};

} // namespace grug
