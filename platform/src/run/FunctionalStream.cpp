#include "FunctionalStream.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <unordered_map>

#include "Intersect.h"
#include "geometry/Error.h"

namespace grug {

bool CameraPrimaries::next(std::vector<Ray>& out, size_t max)
{
    const uint64_t total = uint64_t(m_width) * uint64_t(m_height);
    const size_t n = size_t(std::min<uint64_t>(max, total - m_next));
    primaryRays(m_cam, m_width, m_height, m_next, n, out);
    m_next += n;
    return n > 0;
}

bool FilePrimaries::next(std::vector<Ray>& out, size_t max)
{
    out.clear();
    Ray r;
    while (out.size() < max && m_reader.next(r)) out.push_back(r);
    return !out.empty();
}

HitComparison::HitComparison(std::vector<Scheme> schemes)
    : m_schemes(std::move(schemes)), m_countDiffers(m_schemes.size(), false)
{
}

void HitComparison::add(const std::vector<std::vector<RayJob>>& jobs, const std::vector<std::vector<Hit>>& hits)
{
    if (m_schemes.size() < 2) return;
    std::unordered_map<RayName, size_t, RayNameHash> first;
    first.reserve(jobs[0].size());
    for (size_t i = 0; i < jobs[0].size(); ++i) first[nameOf(jobs[0][i])] = i;
    for (size_t s = 1; s < m_schemes.size(); ++s) {
        if (jobs[s].size() != jobs[0].size()) m_countDiffers[s] = true;
        for (size_t i = 0; i < jobs[s].size(); ++i) {
            const auto it = first.find(nameOf(jobs[s][i]));
            if (it == first.end()) {
                ++m_mismatches;
                continue;
            }
            const Hit& a = hits[0][it->second];
            const Hit& b = hits[s][i];
            const RayJob& jb = jobs[s][i];
            if (jb.query == Query::Closest ? sameHit(a, b) : a.valid() == b.valid()) continue;
            ++m_mismatches;
            if (m_reported) continue;
            m_reported = true;
            std::fprintf(stderr,
                         "grugsim: first disagreement: %s ray (pixel %u) o=(%.9g,%.9g,%.9g) d=(%.9g,%.9g,%.9g) "
                         "[%.9g,%.9g]: %s prim %d t=%.9g, %s prim %d t=%.9g\n",
                         rayTypeName(jb.type), jb.pixel, double(jb.ray.o.x), double(jb.ray.o.y), double(jb.ray.o.z),
                         double(jb.ray.d.x), double(jb.ray.d.y), double(jb.ray.d.z), double(jb.ray.tmin),
                         double(jb.ray.tmax), schemeName(m_schemes[0]), a.prim, double(a.t), schemeName(m_schemes[s]),
                         b.prim, double(b.t));
        }
    }
}

uint64_t HitComparison::mismatches() const
{
    uint64_t n = m_mismatches;
    for (bool d : m_countDiffers) n += d ? 1 : 0;
    return n;
}

namespace {

// The chunk's primary jobs, named by their index in the whole run.
void chunkJobs(const std::vector<Ray>& rays, uint64_t firstRay, Query q, std::vector<RayJob>& out)
{
    out.assign(rays.size(), RayJob{});
    for (size_t i = 0; i < rays.size(); ++i) {
        out[i].ray = rays[i];
        out[i].query = q;
        out[i].pixel = uint32_t(firstRay + i);
        out[i].path = 1;
    }
}

} // namespace

StreamOutcome runFunctionalStream(const MemoryImage& img, PrimaryRays& rays, const StreamOptions& opt,
                                  const std::function<void(const ChunkResults&)>& onChunk)
{
    const size_t schemes = opt.schemes.size();
    GRUG_CHECK(schemes > 0 && opt.chunkRays > 0, "a stream needs a scheme and a chunk size");
    StreamOutcome out;
    std::vector<std::unique_ptr<Kernel>> kernels;
    for (Scheme s : opt.schemes) {
        kernels.push_back(makeKernel(s, img));
        out.stats.emplace_back();
        out.stats.back().scheme = s;
        out.stats.back().burstBytes = opt.burstBytes;
    }
    HitComparison compare(opt.schemes);
    ChunkResults c;
    c.jobs.resize(schemes);
    c.hits.resize(schemes);
    c.traversalReads.resize(schemes);
    std::vector<Ray> chunk;
    uint64_t spawned = 0, traced = 0; // secondary jobs so far, and jobs of finished chunks, every scheme
    if (opt.progress) // an unknown count of primaries (a pipe) is 0: the total is then what is known so far
        opt.progress->setTotal([&] { return std::max(opt.expectedPrimaries * schemes + spawned, traced); });
    struct Finish { // also when an error ends the stream: the total reads `spawned`, which ends here
        Progress* p;
        ~Finish()
        {
            if (!p) return;
            p->finish();
            p->setTotal({});
        }
    } finish{opt.progress};
    while (rays.next(chunk, opt.chunkRays)) {
        if (out.primaries + chunk.size() > UINT32_MAX)
            throw InputError("more than " + std::to_string(UINT32_MAX) +
                             " primary rays: rays are named by a 32-bit index");
        c.firstRay = out.primaries;
        c.primaries = chunk.size();
        for (size_t s = 0; s < schemes; ++s) {
            SchemeStats& st = out.stats[s];
            chunkJobs(chunk, c.firstRay, opt.query, c.jobs[s]);
            c.hits[s].clear();
            c.traversalReads[s].clear();
            const auto t0 = std::chrono::steady_clock::now();
            traceJobs(*kernels[s], img, c.jobs[s], opt.secondary, st, c.hits[s], &c.traversalReads[s], nullptr,
                      opt.progress);
            st.wallSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            st.rays += c.jobs[s].size();
            spawned += c.jobs[s].size() - chunk.size();
            traced += c.jobs[s].size();
        }
        compare.add(c.jobs, c.hits);
        if (onChunk) onChunk(c);
        out.primaries += chunk.size();
    }
    for (size_t s = 0; s < schemes; ++s) out.stats[s].ops = kernels[s]->ops();
    out.mismatches = compare.mismatches();
    return out;
}

} // namespace grug
