#include "Report.h"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "Intersect.h"
#include "rays/RayJobs.h"

namespace grug {

Distribution distribution(const std::vector<uint32_t>& v)
{
    Distribution d;
    if (v.empty()) return d;
    std::vector<uint32_t> s(v);
    std::sort(s.begin(), s.end());
    double sum = 0;
    for (auto x : s) sum += x;
    d.mean = sum / double(s.size());
    auto q = [&](double f) { return s[std::min(s.size() - 1, size_t(f * double(s.size())))]; };
    d.p50 = q(0.5);
    d.p90 = q(0.9);
    d.p99 = q(0.99);
    d.max = s.back();
    return d;
}

Distribution distribution(const CountHistogram& h)
{
    Distribution d;
    const uint64_t n = h.count();
    if (n == 0) return d;
    // As distribution(vector): the sum of integers is exact in a double below 2^53.
    d.mean = double(h.sum()) / double(n);
    auto q = [&](double f) { return h.atRank(std::min(n - 1, uint64_t(f * double(n)))); };
    d.p50 = q(0.5);
    d.p90 = q(0.9);
    d.p99 = q(0.99);
    d.max = h.max();
    return d;
}

static DistributionReport distReport(const Distribution& d)
{
    return {d.mean, d.p50, d.p90, d.p99, d.max};
}

static std::map<std::string, RayTypeReport> rayTypeReports(const SchemeStats& st)
{
    std::map<std::string, RayTypeReport> m;
    for (int t = 0; t < kRayTypeCount; ++t) {
        const TypeStats& ts = st.byType[size_t(t)];
        if (ts.rays == 0) continue; // absent ray types are not reported (and cost nothing)
        const double n = double(ts.rays);
        m[rayTypeName(RayType(t))] = {ts.rays,
                                      ts.hits,
                                      ts.reads,
                                      ts.traversalReads,
                                      ts.bytes,
                                      double(ts.reads) / n,
                                      double(ts.traversalReads) / n,
                                      double(ts.cycles) / n};
    }
    return m;
}

FunctionalReport functionalReport(const SchemeStats& st)
{
    FunctionalReport r;
    for (int i = 0; i < kRegionCount; ++i) {
        if (st.reads[i] == 0) continue;
        r.reads.byRegion[regionName(Region(i))] = st.reads[i];
        r.bytes.byRegion[regionName(Region(i))] = st.bytes[i];
    }
    const double perRay = st.rays ? 1.0 / double(st.rays) : 0.0;
    r.rays = st.rays;
    r.validRays = st.validRays;
    r.hits = st.hits;
    r.reads.total = st.totalReads();
    r.reads.traversal = st.traversalReads();
    r.perRay.traversalReads = distReport(distribution(st.traversalReadsHist));
    r.perRay.reads = distReport(distribution(st.readsHist));
    r.perRay.nodeVisitsMean = double(st.ops.nodeVisits) * perRay;
    r.perRay.triTestsMean = double(st.ops.triTests) * perRay;
    r.perRay.hashLookupsMean = double(st.ops.hashLookups) * perRay;
    r.perRay.groupsVisitedMean = double(st.ops.groupsVisited) * perRay;
    r.perRay.ddaStepsMean = double(st.ops.ddaSteps) * perRay;
    const OpCounts& o = st.ops;
    r.ops = {o.nodeVisits, o.leafVisits, o.triTests, o.pushes, o.pops, o.hashLookups, o.groupsVisited, o.ddaSteps};
    r.byRayType = rayTypeReports(st);
    return r;
}

nlohmann::json schemeTimingJson(const SchemeStats& st)
{
    return {{"wall_seconds", st.wallSeconds},
            {"rays_per_wall_second", st.wallSeconds > 0 ? double(st.rays) / st.wallSeconds : 0.0}};
}

MemoryReport figure5Report(const MemoryImage& img)
{
    const double mb = 1.0 / double(1 << 20);
    const double kd = double(img.size(Region::KdNodes) + img.size(Region::KdLeafLists)) * mb;
    const double tree = double(img.size(Region::GrugNodes) + img.size(Region::GrugLeafLists)) * mb;
    const double boundary = double(img.size(Region::GrugRecords)) * mb;
    const double table = double(img.tableBytes()) * mb; // every region of the table's encoding
    return {kd, tree, boundary, table, tree + boundary + table, double(img.size(Region::Triangles)) * mb};
}

std::string figure5Table(const std::string& scene, uint64_t triangles, const MemoryReport& f5)
{
    char buf[512];
    std::ostringstream os;
    std::snprintf(buf, sizeof buf, "  %-28s %10s %10s %10s %10s %12s %10s\n", "memory (MB, Fig. 5 form)", "polygons",
                  "kd-tree", "GrUG tree", "boundary", "hash table", "total");
    os << buf;
    std::snprintf(buf, sizeof buf, "  %-28s %10llu %10.2f %10.2f %10.2f %12.2f %10.2f\n", scene.substr(0, 28).c_str(),
                  (unsigned long long)triangles, f5.kdTreeMb, f5.grugTreeMb, f5.boundaryMb, f5.hashTableMb,
                  f5.grugTotalMb);
    os << buf;
    return os.str();
}

std::string rayTypeTable(const std::map<std::string, SchemeReport>& schemes)
{
    // Types appear in JSON key order; the table lists them by scheme.
    std::ostringstream os;
    char buf[256];
    bool header = false;
    for (const auto& [name, sch] : schemes) {
        if (sch.byRayType.size() < 2) continue;
        if (!header) {
            std::snprintf(buf, sizeof buf, "  %-6s %-11s %10s %10s %12s %12s\n", "scheme", "ray type", "rays", "hits",
                          "trav.reads/ray", "cycles/ray");
            os << buf;
            header = true;
        }
        for (const auto& [type, t] : sch.byRayType) {
            const double cyc = t.cyclesPerRay;
            char cycles[32];
            if (sch.timed)
                std::snprintf(cycles, sizeof cycles, "%.0f", cyc);
            else
                std::snprintf(cycles, sizeof cycles, "-");
            std::snprintf(buf, sizeof buf, "  %-6s %-11s %10llu %10llu %14.2f %12s\n", name.c_str(), type.c_str(),
                          (unsigned long long)t.rays, (unsigned long long)t.hits, t.traversalReadsPerRay, cycles);
            os << buf;
        }
    }
    return os.str();
}

std::string rateText(double raysPerSecond)
{
    static const char* units[] = {"rays/s", "krays/s", "Mrays/s", "Grays/s"};
    int u = 0;
    double v = raysPerSecond;
    while (u < 3 && v >= 1000.0) {
        v /= 1000.0;
        ++u;
    }
    char buf[48];
    // Three significant digits below 100 in every unit: a run at 0.154 rays/s is not "0 rays/s".
    std::snprintf(buf, sizeof buf, v >= 100.0 ? "%.0f %s" : "%.3g %s", v, units[u]);
    return buf;
}

std::string timedSummary(const std::string& mode, const std::map<std::string, SchemeReport>& schemes)
{
    std::ostringstream os;
    char buf[512];
    os << "  timed (" << mode << "):\n";
    std::snprintf(buf, sizeof buf, "  %-6s %12s %9s %14s %14s %8s %9s %9s %9s %8s %8s\n", "scheme", "cycles", "cyc/ray",
                  "modelled", "DRAM GB/s", "row hit", "noc wait", "dram lat", "table", "DDA hid", "DDA exp");
    os << buf;
    for (const auto& [name, sch] : schemes) {
        if (!sch.timed) continue;
        const TimedReport& t = *sch.timed;
        const DramReport& d = t.dram;
        const double tableWait = t.tableMemory ? t.tableMemory->wait.meanNs : 0.0;
        const double hid = t.overlap ? t.overlap->hiddenFraction : 0.0;
        const double exp = t.overlap ? t.overlap->exposedFraction : 0.0;
        char bw[64];
        std::snprintf(bw, sizeof bw, "%.1f (%.0f%%)", d.bandwidthGbps, d.percentOfPeak);
        std::snprintf(buf, sizeof buf, "  %-6s %12llu %9.0f %14s %14s %8.2f %7.1fns %7.1fns %7.1fns %8.2f %8.2f\n",
                      name.c_str(), (unsigned long long)t.totalCycles, t.cyclesPerRayMean,
                      rateText(t.raysPerSecondModelled).c_str(), bw, d.controller.rowHitRate,
                      t.interconnect.requestWait.meanNs, d.latency.meanNs, tableWait, hid, exp);
        os << buf;
    }
    // Caches (only when one is on): hit rate, misses, merges and MSHR stalls per level.
    for (const auto& [name, sch] : schemes) {
        if (!sch.timed || !sch.timed->caches) continue;
        os << "  " << name << " caches:";
        for (const auto& [level, c] : sch.timed->caches->levels()) {
            std::snprintf(buf, sizeof buf, "  %s hit %.1f%% (%llu misses, %llu merges, %llu MSHR stalls)", level,
                          100.0 * c->hitRate, (unsigned long long)c->misses, (unsigned long long)c->merges,
                          (unsigned long long)c->mshrStalls);
            os << buf;
        }
        os << "\n";
    }
    return os.str();
}

std::string summaryTable(const nlohmann::json& j, const std::vector<SchemeStats>& schemes, bool sharedWall)
{
    std::ostringstream os;
    char buf[256];
    os << "grugsim run: " << j["scene"]["source"].get<std::string>() << "  (" << j["scene"]["triangles"].get<uint64_t>()
       << " triangles, " << j["workload"]["rays"].get<uint64_t>() << " rays, mode "
       << j["workload"]["mode"].get<std::string>() << ")\n";
    os << "  image " << j["image"]["content_hash"].get<std::string>() << ", "
       << j["image"]["total_bytes"].get<uint64_t>() << " bytes\n";
    std::snprintf(buf, sizeof buf, "  %-6s %9s %12s %11s %9s %7s %7s %7s %7s %14s\n", "scheme", "hits", "trav.reads",
                  "tri reads", "reads/ray", "p99", "tri/ray", "grp/ray", "dda/ray", "wall");
    os << buf;
    for (const auto& st : schemes) {
        const Distribution d = distribution(st.traversalReadsHist);
        const double n = st.rays ? double(st.rays) : 1.0;
        std::snprintf(buf, sizeof buf, "  %-6s %9llu %12llu %11llu %9.2f %7u %7.2f %7.2f %7.2f %14s\n",
                      schemeName(st.scheme), (unsigned long long)st.hits, (unsigned long long)st.traversalReads(),
                      (unsigned long long)st.reads[int(Region::Triangles)], d.mean, d.p99, double(st.ops.triTests) / n,
                      double(st.ops.groupsVisited) / n, double(st.ops.ddaSteps) / n,
                      st.wallSeconds > 0 ? rateText(double(st.rays) / st.wallSeconds).c_str() : "-");
        os << buf;
    }
    if (sharedWall)
        os << "  (a trace keeps the timed schemes side by side in one SystemC kernel: the wall rate is each "
              "scheme's rays over the shared wall time)\n";
    if (schemes.size() > 1)
        os << "  hits agree across schemes: " << (j["hits_agree"].get<bool>() ? "yes" : "NO") << "\n";
    if (j["workload"].contains("invalid_rays")) { // in rayFault's order, as the warning says them
        std::string bad;
        const auto& counts = j["workload"]["invalid_rays"];
        for (int f = 1; f < kRayFaultCount; ++f) {
            const uint64_t n = counts.value(rayFaultName(RayFault(f)), uint64_t(0));
            if (n) bad += (bad.empty() ? "" : ", ") + std::to_string(n) + " " + rayFaultName(RayFault(f));
        }
        if (!bad.empty()) os << "  invalid input rays (traced as misses): " << bad << "\n";
    }
    os << figure5Table(j["scene"]["name"].get<std::string>(), j["scene"]["triangles"].get<uint64_t>(),
                       stats::fromJson<MemoryReport>(j["memory_mb"], "memory_mb"));
    return os.str();
}

} // namespace grug
