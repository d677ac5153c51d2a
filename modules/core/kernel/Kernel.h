// The common face of every traversal kernel (kd baseline, GrUG, brute force): a
// resumable step machine that asks for memory and decodes what it is given. The
// functional driver and the timed core models drive kernels only through this.
#pragma once

#include "MemPort.h"
#include "geometry/Ray.h"

namespace grug {

class Kernel {
public:
    virtual ~Kernel() = default;
    // Starts a new ray. The kernel may be done at once (a miss that needs no memory).
    virtual void start(const Ray& ray, Query q) = 0;
    virtual bool done() const = 0;
    virtual const MemRequest& request() const = 0; // valid while !done()
    virtual void supply(const uint8_t* data) = 0;  // the bytes of request()
    virtual const Hit& hit() const = 0;            // valid once done()
    OpCounts& ops() { return m_ops; }
    const OpCounts& ops() const { return m_ops; }

protected:
    OpCounts m_ops;
};

} // namespace grug
