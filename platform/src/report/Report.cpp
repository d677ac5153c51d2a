#include "Report.h"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "Intersect.h"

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

static nlohmann::json distJson(const Distribution& d)
{
    return {{"mean", d.mean}, {"p50", d.p50}, {"p90", d.p90}, {"p99", d.p99}, {"max", d.max}};
}

nlohmann::json schemeStatsJson(const SchemeStats& st)
{
    nlohmann::json reads = nlohmann::json::object(), bytes = nlohmann::json::object();
    for (int i = 0; i < kRegionCount; ++i) {
        if (st.reads[i] == 0) continue;
        reads[regionName(Region(i))] = st.reads[i];
        bytes[regionName(Region(i))] = st.bytes[i];
    }
    const double perRay = st.rays ? 1.0 / double(st.rays) : 0.0;
    return {
        {"rays", st.rays},
        {"valid_rays", st.validRays},
        {"hits", st.hits},
        {"reads", {{"total", st.totalReads()}, {"traversal", st.traversalReads()}, {"by_region", reads}}},
        {"bytes", {{"by_region", bytes}}},
        {"per_ray",
         {{"traversal_reads", distJson(distribution(st.traversalReadsHist))},
          {"reads", distJson(distribution(st.readsHist))},
          {"node_visits_mean", double(st.ops.nodeVisits) * perRay},
          {"tri_tests_mean", double(st.ops.triTests) * perRay},
          {"hash_lookups_mean", double(st.ops.hashLookups) * perRay},
          {"groups_visited_mean", double(st.ops.groupsVisited) * perRay},
          {"dda_steps_mean", double(st.ops.ddaSteps) * perRay}}},
        {"ops",
         {{"node_visits", st.ops.nodeVisits},
          {"leaf_visits", st.ops.leafVisits},
          {"tri_tests", st.ops.triTests},
          {"pushes", st.ops.pushes},
          {"pops", st.ops.pops},
          {"hash_lookups", st.ops.hashLookups},
          {"groups_visited", st.ops.groupsVisited},
          {"dda_steps", st.ops.ddaSteps}}},
    };
}

nlohmann::json schemeTimingJson(const SchemeStats& st)
{
    return {{"wall_seconds", st.wallSeconds},
            {"rays_per_wall_second", st.wallSeconds > 0 ? double(st.rays) / st.wallSeconds : 0.0}};
}

nlohmann::json figure5Json(const MemoryImage& img)
{
    const double mb = 1.0 / double(1 << 20);
    const double kd = double(img.size(Region::KdNodes) + img.size(Region::KdLeafLists)) * mb;
    const double tree = double(img.size(Region::GrugNodes) + img.size(Region::GrugLeafLists)) * mb;
    const double boundary = double(img.size(Region::GrugRecords)) * mb;
    const double table = double(img.tableBytes()) * mb; // every region of the table's encoding
    return {{"kd_tree_mb", kd},     {"grug_tree_mb", tree},          {"boundary_mb", boundary},
            {"hash_table_mb", table}, {"grug_total_mb", tree + boundary + table},
            {"triangles_mb", double(img.size(Region::Triangles)) * mb}};
}

std::string figure5Table(const std::string& scene, uint64_t triangles, const nlohmann::json& f5)
{
    char buf[512];
    std::ostringstream os;
    std::snprintf(buf, sizeof buf, "  %-28s %10s %10s %10s %10s %12s %10s\n", "memory (MB, Fig. 5 form)", "polygons",
                  "kd-tree", "GrUG tree", "boundary", "hash table", "total");
    os << buf;
    std::snprintf(buf, sizeof buf, "  %-28s %10llu %10.2f %10.2f %10.2f %12.2f %10.2f\n", scene.substr(0, 28).c_str(),
                  (unsigned long long)triangles, f5["kd_tree_mb"].get<double>(), f5["grug_tree_mb"].get<double>(),
                  f5["boundary_mb"].get<double>(), f5["hash_table_mb"].get<double>(), f5["grug_total_mb"].get<double>());
    os << buf;
    return os.str();
}

std::string rayTypeTable(const nlohmann::json& j)
{
    // Types appear in JSON key order; the table lists them by scheme.
    std::ostringstream os;
    char buf[256];
    bool header = false;
    for (const auto& [name, sch] : j["schemes"].items()) {
        if (!sch.contains("by_ray_type") || sch["by_ray_type"].size() < 2) continue;
        if (!header) {
            std::snprintf(buf, sizeof buf, "  %-6s %-11s %10s %10s %12s %12s\n", "scheme", "ray type", "rays", "hits",
                          "trav.reads/ray", "cycles/ray");
            os << buf;
            header = true;
        }
        for (const auto& [type, t] : sch["by_ray_type"].items()) {
            const double cyc = t["cycles_per_ray"].get<double>();
            char cycles[32];
            if (sch.contains("timed")) std::snprintf(cycles, sizeof cycles, "%.0f", cyc);
            else std::snprintf(cycles, sizeof cycles, "-");
            std::snprintf(buf, sizeof buf, "  %-6s %-11s %10llu %10llu %14.2f %12s\n", name.c_str(), type.c_str(),
                          (unsigned long long)t["rays"].get<uint64_t>(), (unsigned long long)t["hits"].get<uint64_t>(),
                          t["traversal_reads_per_ray"].get<double>(), cycles);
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

std::string timedSummary(const nlohmann::json& j)
{
    std::ostringstream os;
    char buf[512];
    os << "  timed (" << j["workload"]["mode"].get<std::string>() << "):\n";
    std::snprintf(buf, sizeof buf, "  %-6s %12s %9s %14s %14s %8s %9s %9s %9s %8s %8s\n", "scheme", "cycles",
                  "cyc/ray", "modelled", "DRAM GB/s", "row hit", "noc wait", "dram lat", "table", "DDA hid", "DDA exp");
    os << buf;
    for (const auto& [name, sch] : j["schemes"].items()) {
        if (!sch.contains("timed")) continue;
        const auto& t = sch["timed"];
        const auto& d = t["dram"];
        const double tableWait = t.contains("table_memory") ? t["table_memory"]["wait"]["mean_ns"].get<double>() : 0.0;
        const double hid = t.contains("overlap") ? t["overlap"]["hidden_fraction"].get<double>() : 0.0;
        const double exp = t.contains("overlap") ? t["overlap"]["exposed_fraction"].get<double>() : 0.0;
        char bw[64];
        std::snprintf(bw, sizeof bw, "%.1f (%.0f%%)", d["bandwidth_gbps"].get<double>(),
                      d["percent_of_peak"].get<double>());
        std::snprintf(buf, sizeof buf, "  %-6s %12llu %9.0f %14s %14s %8.2f %7.1fns %7.1fns %7.1fns %8.2f %8.2f\n",
                      name.c_str(), (unsigned long long)t["total_cycles"].get<uint64_t>(),
                      t["cycles_per_ray_mean"].get<double>(),
                      rateText(t["rays_per_second_modelled"].get<double>()).c_str(), bw,
                      d["controller"]["row_hit_rate"].get<double>(),
                      t["interconnect"]["request_wait"]["mean_ns"].get<double>(),
                      d["latency"]["mean_ns"].get<double>(), tableWait, hid, exp);
        os << buf;
    }
    // Caches (only when one is on): hit rate, misses, merges and MSHR stalls per level.
    for (const auto& [name, sch] : j["schemes"].items()) {
        if (!sch.contains("timed") || !sch["timed"].contains("caches")) continue;
        os << "  " << name << " caches:";
        for (const auto& [level, c] : sch["timed"]["caches"].items()) {
            std::snprintf(buf, sizeof buf, "  %s hit %.1f%% (%llu misses, %llu merges, %llu MSHR stalls)", level.c_str(),
                          100.0 * c["hit_rate"].get<double>(), (unsigned long long)c["misses"].get<uint64_t>(),
                          (unsigned long long)c["merges"].get<uint64_t>(),
                          (unsigned long long)c["mshr_stalls"].get<uint64_t>());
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
    os << "grugsim run: " << j["scene"]["source"].get<std::string>() << "  ("
       << j["scene"]["triangles"].get<uint64_t>() << " triangles, " << j["workload"]["rays"].get<uint64_t>()
       << " rays, mode " << j["workload"]["mode"].get<std::string>() << ")\n";
    os << "  image " << j["image"]["content_hash"].get<std::string>() << ", "
       << j["image"]["total_bytes"].get<uint64_t>() << " bytes\n";
    std::snprintf(buf, sizeof buf, "  %-6s %9s %12s %11s %9s %7s %7s %7s %7s %14s\n", "scheme", "hits",
                  "trav.reads", "tri reads", "reads/ray", "p99", "tri/ray", "grp/ray", "dda/ray", "wall");
    os << buf;
    for (const auto& st : schemes) {
        const Distribution d = distribution(st.traversalReadsHist);
        const double n = st.rays ? double(st.rays) : 1.0;
        std::snprintf(buf, sizeof buf, "  %-6s %9llu %12llu %11llu %9.2f %7u %7.2f %7.2f %7.2f %14s\n",
                      schemeName(st.scheme), (unsigned long long)st.hits,
                      (unsigned long long)st.traversalReads(),
                      (unsigned long long)st.reads[int(Region::Triangles)], d.mean, d.p99,
                      double(st.ops.triTests) / n, double(st.ops.groupsVisited) / n,
                      double(st.ops.ddaSteps) / n,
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
                       j["memory_mb"]);
    return os.str();
}

} // namespace grug
