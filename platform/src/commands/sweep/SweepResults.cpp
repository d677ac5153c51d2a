// results.csv; see SweepResults.h.
#include "SweepResults.h"

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "AtomicFile.h"

namespace grug::sweep {

namespace fs = std::filesystem;

namespace {

std::string csvField(const std::string& s)
{
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
}

struct Column {
    const char* name;
    std::vector<const char*> path; // under schemes.<scheme>
    bool timed;
};

const std::vector<Column>& schemeColumns()
{
    static const std::vector<Column> c = {
        {"rays", {"rays"}, false},
        {"hits", {"hits"}, false},
        {"traversal_reads_per_ray", {"per_ray", "traversal_reads", "mean"}, false},
        {"reads_total", {"reads", "total"}, false},
        {"total_cycles", {"timed", "total_cycles"}, true},
        {"rays_per_second_modelled", {"timed", "rays_per_second_modelled"}, true},
        {"dram_bandwidth_gbps", {"timed", "dram", "bandwidth_gbps"}, true},
        {"noc_request_wait_mean_ns", {"timed", "interconnect", "request_wait", "mean_ns"}, true},
        {"table_memory_wait_mean_ns", {"timed", "table_memory", "wait", "mean_ns"}, true},
        {"overlap_hidden_fraction", {"timed", "overlap", "hidden_fraction"}, true},
        {"dram_latency_mean_ns", {"timed", "dram", "latency", "mean_ns"}, true},
        {"dram_data_bus_utilisation", {"timed", "dram", "controller", "data_bus_utilisation"}, true},
        {"dram_row_hit_rate", {"timed", "dram", "controller", "row_hit_rate"}, true},
        // Energy (docs/ENERGY.md): per ray by component (plot_sweep.py --energy stacks them).
        {"energy_per_ray_pj", {"energy", "per_ray_pj", "total"}, false},
        {"energy_on_chip_per_ray_pj", {"energy", "per_ray_pj", "on_chip"}, false},
        {"energy_core_per_ray_pj", {"energy", "per_ray_pj", "core"}, false},
        {"energy_grug_unit_per_ray_pj", {"energy", "per_ray_pj", "grug_unit"}, false},
        {"energy_table_memory_per_ray_pj", {"energy", "per_ray_pj", "table_memory"}, false},
        {"energy_done_buffer_per_ray_pj", {"energy", "per_ray_pj", "done_buffer"}, false},
        {"energy_cache_per_ray_pj", {"energy", "per_ray_pj", "cache"}, false},
        {"energy_dram_per_ray_pj", {"energy", "per_ray_pj", "dram"}, false},
        {"mrays_per_joule", {"energy", "mrays_per_joule"}, false},
        {"average_power_mw", {"energy", "average_power_mw", "total"}, true},
        {"area_mm2", {"area", "total_mm2"}, false},
    };
    return c;
}

// A stats.json leaf as CSV text; "" when absent. nlohmann prints numbers in
// shortest round-trip form, so the text depends only on the value.
std::string at(const nlohmann::json& j, const std::vector<const char*>& path)
{
    const nlohmann::json* p = &j;
    for (const char* k : path) {
        if (!p->is_object() || !p->contains(k)) return "";
        p = &(*p)[k];
    }
    return p->is_string() ? p->get<std::string>() : p->dump();
}

} // namespace

void writeResults(const SweepSpec& spec, const std::vector<SweepPoint>& points, const fs::path& dir)
{
    std::vector<nlohmann::json> stats(points.size());
    std::set<std::string> schemes;
    bool timed = false;
    for (size_t i = 0; i < points.size(); ++i) {
        const fs::path f = dir / "points" / points[i].id / "stats.json";
        std::ifstream in(f);
        if (!in) continue;
        try {
            stats[i] = nlohmann::json::parse(in);
        } catch (const std::exception&) {
            continue;
        }
        if (stats[i].contains("schemes"))
            for (const auto& [name, s] : stats[i]["schemes"].items()) {
                schemes.insert(name);
                timed = timed || s.contains("timed");
            }
    }
    std::ostringstream csv;
    csv << "id,status";
    for (const SweepAxis& a : spec.axes) csv << "," << csvField(a.key);
    for (const auto& s : schemes)
        for (const Column& c : schemeColumns())
            if (!c.timed || timed) csv << "," << s << "." << c.name;
    csv << ",grug_total_mb,hash_table_mb\n";
    for (size_t i = 0; i < points.size(); ++i) {
        const bool ok = !stats[i].is_null();
        const bool failed = fs::exists(dir / "points" / (points[i].id + ".failed"));
        csv << points[i].id << "," << (ok ? "ok" : failed ? "failed" : "missing");
        for (const auto& v : points[i].axisDisplay) csv << "," << csvField(v);
        for (const auto& s : schemes)
            for (const Column& c : schemeColumns()) {
                if (c.timed && !timed) continue;
                csv << ",";
                if (ok && stats[i]["schemes"].contains(s)) csv << csvField(at(stats[i]["schemes"][s], c.path));
            }
        csv << "," << (ok ? at(stats[i], {"memory_mb", "grug_total_mb"}) : "") << ","
            << (ok ? at(stats[i], {"memory_mb", "hash_table_mb"}) : "") << "\n";
    }
    writeFileAtomic((dir / "results.csv").string(), csv.str());
}

} // namespace grug::sweep
