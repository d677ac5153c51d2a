#include "FunctionalRun.h"

#include <chrono>

#include "GrugTraversal.h"
#include "KdTraversal.h"

namespace grug {

const char* schemeName(Scheme s) { return s == Scheme::Kd ? "kd" : "grug"; }

bool parseScheme(const std::string& s, Scheme& out)
{
    if (s == "kd") out = Scheme::Kd;
    else if (s == "grug") out = Scheme::Grug;
    else return false;
    return true;
}

std::unique_ptr<Kernel> makeKernel(Scheme s, const MemoryImage& img)
{
    switch (s) {
    case Scheme::Kd: {
        if (!img.constants.hasKd) throw InputError("the memory image has no kd-tree");
        KdKernelConfig cfg;
        cfg.refs = {img.base(Region::KdNodes), img.base(Region::KdLeafLists), img.base(Region::Triangles),
                    Region::KdNodes, Region::KdLeafLists};
        cfg.sceneBox = img.constants.sceneBox();
        return std::make_unique<KdTraversal>(cfg);
    }
    case Scheme::Grug: {
        if (!img.constants.hasGrug) throw InputError("the memory image has no GrUG structure");
        GrugKernelConfig cfg;
        cfg.grid = img.constants.grid();
        cfg.marginUnits = img.constants.marginUnits;
        cfg.tableBase = img.base(Region::HashTable);
        cfg.recordBase = img.base(Region::GrugRecords);
        cfg.refs = {img.base(Region::GrugNodes), img.base(Region::GrugLeafLists), img.base(Region::Triangles),
                    Region::GrugNodes, Region::GrugLeafLists};
        cfg.sceneBox = img.constants.sceneBox();
        return std::make_unique<GrugTraversal>(cfg);
    }
    }
    throw InputError(std::string("scheme '") + schemeName(s) + "' is not available in this build");
}

uint64_t SchemeStats::traversalReads() const
{
    uint64_t n = 0;
    for (int i = 0; i < kRegionCount; ++i)
        if (isTraversalRegion(Region(i))) n += reads[i];
    return n;
}

uint64_t SchemeStats::totalReads() const
{
    uint64_t n = 0;
    for (auto r : reads) n += r;
    return n;
}

SchemeStats runFunctional(const MemoryImage& img, Scheme scheme, const std::vector<Ray>& rays, Query q,
                          std::vector<Hit>* hits)
{
    SchemeStats st;
    st.scheme = scheme;
    st.rays = rays.size();
    st.traversalReadsPerRay.resize(rays.size());
    st.readsPerRay.resize(rays.size());
    if (hits) hits->resize(rays.size());
    auto kernel = makeKernel(scheme, img);
    const auto t0 = std::chrono::steady_clock::now();
    for (size_t i = 0; i < rays.size(); ++i) {
        kernel->start(rays[i], q);
        if (rayIsValid(rays[i])) ++st.validRays;
        uint32_t trav = 0, all = 0;
        while (!kernel->done()) {
            const MemRequest& rq = kernel->request();
            const uint8_t* data = img.at(rq.region, rq.addr, rq.bytes);
            ++st.reads[int(rq.region)];
            st.bytes[int(rq.region)] += rq.bytes;
            ++all;
            if (isTraversalRegion(rq.region)) ++trav;
            kernel->supply(data);
        }
        st.traversalReadsPerRay[i] = trav;
        st.readsPerRay[i] = all;
        const Hit& h = kernel->hit();
        if (h.valid()) ++st.hits;
        if (hits) (*hits)[i] = h;
    }
    st.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    st.ops = kernel->ops();
    return st;
}

} // namespace grug
