// The stack kd-tree baseline: clip the ray to the scene box, then one KdWalker
// over the whole tree.
#pragma once

#include "Kernel.h"
#include "KdWalker.h"

namespace grug {

struct KdKernelConfig {
    KdTreeRefs refs;
    Aabb sceneBox; // the kd root box, float, containing every triangle
};

class KdTraversal final : public Kernel {
public:
    explicit KdTraversal(const KdKernelConfig& cfg) : m_cfg(cfg) {}
    void start(const Ray& ray, Query q) override;
    bool done() const override { return m_done; }
    const MemRequest& request() const override { return m_walker.request(); }
    void supply(const uint8_t* data) override;
    const Hit& hit() const override { return m_best; }

private:
    KdKernelConfig m_cfg;
    RayCtx m_ray;
    KdWalker m_walker;
    Hit m_best;
    bool m_done = true;
};

} // namespace grug
