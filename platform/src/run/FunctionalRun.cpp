#include "FunctionalRun.h"

#include <algorithm>
#include <chrono>

#include "GrugTraversal.h"
#include "geometry/Error.h"
#include "KdTraversal.h"

namespace grug {

const char* schemeName(Scheme s)
{
    return s == Scheme::Kd ? "kd" : "grug";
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
        cfg.table = img.constants.tableLayout();
        const bool direct = cfg.table.encoding == TableEncoding::Direct;
        cfg.tableBase = img.base(direct ? Region::HashTable : Region::TableBricks);
        cfg.cellsBase = img.base(Region::TableCells);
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
    std::vector<RayJob> jobs = primaryJobs(rays, q);
    return runFunctionalJobs(img, scheme, jobs, nullptr, hits);
}

uint32_t CountHistogram::atRank(uint64_t rank) const
{
    uint64_t seen = 0;
    for (size_t v = 0; v < m_dense.size(); ++v) {
        seen += m_dense[v];
        if (rank < seen) return uint32_t(v);
    }
    for (const auto& [v, n] : m_sparse) {
        seen += n;
        if (rank < seen) return v;
    }
    GRUG_CHECK(false, "histogram rank " << rank << " past its " << m_count << " values");
    return 0;
}

uint32_t CountHistogram::max() const
{
    if (!m_sparse.empty()) return m_sparse.rbegin()->first;
    for (size_t v = m_dense.size(); v-- > 0;)
        if (m_dense[v]) return uint32_t(v);
    return 0;
}

void traceJobs(Kernel& kernel, const MemoryImage& img, std::vector<RayJob>& jobs, const SecondaryRays* secondary,
               SchemeStats& st, std::vector<Hit>& hits, std::vector<uint32_t>* traversalReads,
               std::vector<uint32_t>* reads, Progress* progress)
{
    const uint64_t burstMask = st.burstBytes ? ~uint64_t(st.burstBytes - 1) : 0;
    for (size_t i = 0; i < jobs.size(); ++i) {
        const RayJob job = jobs[i]; // copy: spawning below may reallocate jobs
        kernel.start(job.ray, job.query);
        if (rayIsValid(job.ray)) ++st.validRays;
        const uint64_t triBefore = kernel.ops().triTests;
        uint32_t trav = 0, all = 0;
        uint64_t bytes = 0;
        while (!kernel.done()) {
            const MemRequest& rq = kernel.request();
            const uint8_t* data = img.at(rq.region, rq.addr, rq.bytes);
            ++st.reads[int(rq.region)];
            st.bytes[int(rq.region)] += rq.bytes;
            if (burstMask) // bursts from the one holding the first byte to the one holding the last
                st.bursts[int(rq.region)] +=
                    ((rq.addr + std::max<uint32_t>(rq.bytes, 1) - 1 - (rq.addr & burstMask)) / st.burstBytes) + 1;
            bytes += rq.bytes;
            ++all;
            if (isTraversalRegion(rq.region)) ++trav;
            kernel.supply(data);
        }
        if (traversalReads) traversalReads->push_back(trav);
        if (reads) reads->push_back(all);
        st.traversalReadsHist.add(trav);
        st.readsHist.add(all);
        const Hit& h = kernel.hit();
        if (h.valid()) ++st.hits;
        TypeStats& ts = st.byType[int(job.type)];
        ++ts.rays;
        ts.hits += h.valid();
        ts.reads += all;
        ts.traversalReads += trav;
        ts.bytes += bytes;
        ts.triTests += kernel.ops().triTests - triBefore;
        hits.push_back(h);
        if (secondary) secondary->spawn(job, h, jobs);
        if (progress) progress->tick();
    }
}

SchemeStats runFunctionalJobs(const MemoryImage& img, Scheme scheme, std::vector<RayJob>& jobs,
                              const SecondaryRays* secondary, std::vector<Hit>* hits, Progress* progress)
{
    SchemeStats st;
    st.scheme = scheme;
    auto kernel = makeKernel(scheme, img);
    std::vector<Hit> local;
    std::vector<Hit>& out = hits ? *hits : local;
    out.clear();
    const auto t0 = std::chrono::steady_clock::now();
    traceJobs(*kernel, img, jobs, secondary, st, out, &st.traversalReadsPerRay, &st.readsPerRay, progress);
    st.rays = jobs.size();
    st.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    st.ops = kernel->ops();
    return st;
}

} // namespace grug
