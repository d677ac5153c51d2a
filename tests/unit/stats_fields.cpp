// The stats registry (StatsFields.h): one fields() list writes a struct's JSON and
// reads it back. Round trips of nested, optional, vector and map fields; JSON number
// types (unsigned, signed, float) as the C++ types say; strict reads whose errors
// name the full path.
#include <gtest/gtest.h>

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "StatsFields.h"

using grug::stats::fromJson;
using grug::stats::StatsError;
using grug::stats::toJson;

namespace {

struct Latency {
    uint64_t count = 0;
    double meanNs = 0;
    std::vector<uint64_t> histogram;
    template <class V> void fields(V& v)
    {
        v("count", count);
        v("mean_ns", meanNs);
        v("histogram", histogram);
    }
};

struct Region {
    uint64_t bytes = 0;
    double gbps = 0;
    template <class V> void fields(V& v)
    {
        v("bytes", bytes);
        v("gbps", gbps);
    }
};

struct Channel {
    uint32_t requests = 0;
    std::optional<double> queueMean; // AT only
    template <class V> void fields(V& v)
    {
        v("requests", requests);
        v("queue_mean", queueMean);
    }
};

struct Dram {
    std::string model;
    bool banked = false;
    int delta = 0;
    Latency latency;
    std::vector<Channel> channels;
    std::map<std::string, Region> byRegion;
    std::optional<Latency> backlog;
    std::optional<double> power; // null when empty
    nlohmann::json extra;
    template <class V> void fields(V& v)
    {
        v("model", model);
        v("banked", banked);
        v("delta", delta);
        v("latency", latency);
        v("channels", channels);
        v("by_region", byRegion);
        v("backlog", backlog);
        v.nullable("power", power);
        v("extra", extra);
    }
};

Dram sample()
{
    Dram d;
    d.model = "queued";
    d.banked = true;
    d.delta = -3;
    d.latency = {8, 8.0, {1, 0, 2}};
    d.channels = {{5, 1.5}, {7, std::nullopt}};
    d.byRegion = {{"kd_nodes", {64, 0.25}}, {"triangles", {128, 2.0}}};
    d.power = 3.0;
    d.extra = {{"note", "kept as JSON"}};
    return d;
}

std::string errorOf(const nlohmann::json& j, const std::string& path = "")
{
    try {
        Dram d;
        fromJson(j, d, path);
    } catch (const StatsError& e) {
        return e.what();
    }
    return "";
}

} // namespace

TEST(StatsFields, WritesKeysAndNumberTypes)
{
    const nlohmann::json j = toJson(sample());
    EXPECT_EQ(j.dump(), R"({"banked":true,"by_region":{"kd_nodes":{"bytes":64,"gbps":0.25},)"
                        R"("triangles":{"bytes":128,"gbps":2.0}},"channels":[{"queue_mean":1.5,"requests":5},)"
                        R"({"requests":7}],"delta":-3,"extra":{"note":"kept as JSON"},"latency":{"count":8,)"
                        R"("histogram":[1,0,2],"mean_ns":8.0},"model":"queued","power":3.0})");
    EXPECT_TRUE(j["latency"]["count"].is_number_unsigned());
    EXPECT_TRUE(j["latency"]["mean_ns"].is_number_float()); // 8.0, not 8
    EXPECT_TRUE(j["delta"].is_number_integer());
    EXPECT_FALSE(j["delta"].is_number_unsigned());
    EXPECT_FALSE(j.contains("backlog")); // an empty optional is absent
    EXPECT_FALSE(j["channels"][1].contains("queue_mean"));
    Dram d = sample();
    d.power.reset();
    EXPECT_TRUE(toJson(d).at("power").is_null()); // a nullable one is null
}

TEST(StatsFields, RoundTrips)
{
    Dram d = sample();
    d.backlog = Latency{2, 0.5, {}};
    const nlohmann::json j = toJson(d);
    const Dram back = fromJson<Dram>(j);
    EXPECT_EQ(toJson(back), j);
    EXPECT_EQ(back.channels.size(), 2u);
    EXPECT_EQ(back.channels[0].queueMean, 1.5);
    EXPECT_FALSE(back.channels[1].queueMean.has_value());
    ASSERT_TRUE(back.backlog.has_value());
    EXPECT_EQ(back.backlog->count, 2u);
    EXPECT_EQ(back.byRegion.at("triangles").bytes, 128u);
    EXPECT_EQ(back.delta, -3);
    EXPECT_EQ(back.extra["note"], "kept as JSON");
    d.power.reset();
    EXPECT_FALSE(fromJson<Dram>(toJson(d)).power.has_value());
    // The text round trips too: the number types survive dump and parse.
    EXPECT_EQ(toJson(fromJson<Dram>(nlohmann::json::parse(j.dump()))).dump(), j.dump());
}

TEST(StatsFields, ErrorsNameThePath)
{
    nlohmann::json j = toJson(sample());
    j["latency"].erase("mean_ns");
    EXPECT_EQ(errorOf(j, "schemes.grug.timed.dram"), "schemes.grug.timed.dram.latency.mean_ns: missing");
    j = toJson(sample());
    j["channels"][1]["requests"] = "seven";
    EXPECT_EQ(errorOf(j, "dram"), "dram.channels[1].requests: expected unsigned integer, found string");
    j = toJson(sample());
    j["by_region"]["triangles"]["gbps"] = nullptr;
    EXPECT_EQ(errorOf(j), "by_region.triangles.gbps: expected number, found null");
    j = toJson(sample());
    j["latency"]["count"] = -1;
    EXPECT_EQ(errorOf(j), "latency.count: expected unsigned integer, found a negative value");
    j = toJson(sample());
    j["latency"]["count"] = 1.5;
    EXPECT_EQ(errorOf(j), "latency.count: expected unsigned integer, found float");
    j = toJson(sample());
    j["channels"][0]["requests"] = uint64_t(1) << 40; // a uint32_t field
    EXPECT_EQ(errorOf(j), "channels[0].requests: value out of range");
    j = toJson(sample());
    j.erase("power"); // nullable: may be null, not absent
    EXPECT_EQ(errorOf(j), "power: missing");
    j = toJson(sample());
    j["channels"][0]["queue_mean"] = "x"; // an optional that is present must be right
    EXPECT_EQ(errorOf(j), "channels[0].queue_mean: expected number, found string");
    EXPECT_EQ(errorOf(nlohmann::json::array()), "(root): expected object, found array");
    j = toJson(sample());
    j["unlisted"] = 1; // keys the struct does not list are ignored
    EXPECT_EQ(errorOf(j), "");
}
