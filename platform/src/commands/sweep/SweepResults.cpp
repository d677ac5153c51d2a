// results.csv; see SweepResults.h.
#include "SweepResults.h"

#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "AtomicFile.h"
#include "Report.h"
#include "SchemeReport.h"
#include "StatsFields.h"
#include "geometry/Error.h"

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

// A column's cell of one scheme: a number, or null for an empty cell (a block the
// point's run has not: timed in functional mode, table_memory and overlap for kd).
using Cell = nlohmann::json;

struct Column {
    const char* name;
    std::function<Cell(const SchemeReport&)> value;
    bool timed;
};

// A timed figure: empty when the point ran functional.
template <class F> Column timedColumn(const char* name, F f)
{
    return {name, [f](const SchemeReport& s) { return s.timed ? Cell(f(*s.timed)) : Cell(); }, true};
}

const std::vector<Column>& schemeColumns()
{
    using S = const SchemeReport&;
    using T = const TimedReport&;
    static const std::vector<Column> c = {
        {"rays", [](S s) { return Cell(s.rays); }, false},
        {"hits", [](S s) { return Cell(s.hits); }, false},
        {"traversal_reads_per_ray", [](S s) { return Cell(s.perRay.traversalReads.mean); }, false},
        {"reads_total", [](S s) { return Cell(s.reads.total); }, false},
        timedColumn("total_cycles", [](T t) { return Cell(t.totalCycles); }),
        timedColumn("rays_per_second_modelled", [](T t) { return Cell(t.raysPerSecondModelled); }),
        timedColumn("dram_bandwidth_gbps", [](T t) { return Cell(t.dram.bandwidthGbps); }),
        timedColumn("noc_request_wait_mean_ns", [](T t) { return Cell(t.interconnect.requestWait.meanNs); }),
        timedColumn("table_memory_wait_mean_ns",
                    [](T t) { return t.tableMemory ? Cell(t.tableMemory->wait.meanNs) : Cell(); }),
        timedColumn("overlap_hidden_fraction",
                    [](T t) { return t.overlap ? Cell(t.overlap->hiddenFraction) : Cell(); }),
        timedColumn("dram_latency_mean_ns", [](T t) { return Cell(t.dram.latency.meanNs); }),
        timedColumn("dram_data_bus_utilisation", [](T t) { return Cell(t.dram.controller.dataBusUtilisation); }),
        timedColumn("dram_row_hit_rate", [](T t) { return Cell(t.dram.controller.rowHitRate); }),
        // Energy (docs/ENERGY.md): per ray by component (plot_sweep.py --energy stacks them).
        {"energy_per_ray_pj", [](S s) { return Cell(s.energy.perRayPj.total); }, false},
        {"energy_on_chip_per_ray_pj", [](S s) { return Cell(s.energy.perRayPj.onChip); }, false},
        {"energy_core_per_ray_pj", [](S s) { return Cell(s.energy.perRayPj.core); }, false},
        {"energy_grug_unit_per_ray_pj", [](S s) { return Cell(s.energy.perRayPj.grugUnit); }, false},
        {"energy_table_memory_per_ray_pj", [](S s) { return Cell(s.energy.perRayPj.tableMemory); }, false},
        {"energy_done_buffer_per_ray_pj", [](S s) { return Cell(s.energy.perRayPj.doneBuffer); }, false},
        {"energy_cache_per_ray_pj", [](S s) { return Cell(s.energy.perRayPj.cache); }, false},
        {"energy_dram_per_ray_pj", [](S s) { return Cell(s.energy.perRayPj.dram); }, false},
        {"mrays_per_joule", [](S s) { return Cell(s.energy.mraysPerJoule); }, false},
        {"average_power_mw",
         [](S s) { return s.energy.averagePowerMw ? Cell(s.energy.averagePowerMw->total) : Cell(); }, true},
        {"area_mm2", [](S s) { return Cell(s.area.totalMm2); }, false},
    };
    return c;
}

// A cell as CSV text; "" when empty. nlohmann prints numbers in shortest round-trip
// form, so the text depends only on the value (and an integer stays an integer).
std::string cellText(const Cell& c)
{
    if (c.is_null()) return "";
    return c.is_string() ? c.get<std::string>() : c.dump();
}

// A point's stats.json: its schemes typed (a missing figure is an error naming the
// file and the figure) and its memory_mb.
struct PointStats {
    std::map<std::string, SchemeReport> schemes;
    MemoryReport memory;
};

std::optional<PointStats> readPoint(const fs::path& f)
{
    std::ifstream in(f);
    if (!in) return std::nullopt;
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(in);
    } catch (const std::exception&) {
        return std::nullopt;
    }
    try {
        PointStats p;
        p.schemes = schemeReports(j);
        if (!j.contains("memory_mb")) throw stats::StatsError("memory_mb: missing");
        stats::fromJson(j["memory_mb"], p.memory, "memory_mb");
        return p;
    } catch (const stats::StatsError& e) {
        throw InputError(f.string() + ": " + e.what());
    }
}

} // namespace

void writeResults(const SweepSpec& spec, const std::vector<SweepPoint>& points, const fs::path& dir)
{
    std::vector<std::optional<PointStats>> stats(points.size());
    std::set<std::string> schemes;
    bool timed = false;
    for (size_t i = 0; i < points.size(); ++i) {
        stats[i] = readPoint(dir / "points" / points[i].id / "stats.json");
        if (!stats[i]) continue;
        for (const auto& [name, s] : stats[i]->schemes) {
            schemes.insert(name);
            timed = timed || s.timed.has_value();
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
        const bool ok = stats[i].has_value();
        const bool failed = fs::exists(dir / "points" / (points[i].id + ".failed"));
        csv << points[i].id << "," << (ok ? "ok" : failed ? "failed" : "missing");
        for (const auto& v : points[i].axisDisplay) csv << "," << csvField(v);
        for (const auto& s : schemes)
            for (const Column& c : schemeColumns()) {
                if (c.timed && !timed) continue;
                csv << ",";
                if (!ok) continue;
                const auto it = stats[i]->schemes.find(s);
                if (it != stats[i]->schemes.end()) csv << csvField(cellText(c.value(it->second)));
            }
        csv << "," << (ok ? cellText(stats[i]->memory.grugTotalMb) : "") << ","
            << (ok ? cellText(stats[i]->memory.hashTableMb) : "") << "\n";
    }
    writeFileAtomic((dir / "results.csv").string(), csv.str());
}

} // namespace grug::sweep
