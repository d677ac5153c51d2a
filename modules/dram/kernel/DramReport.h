// stats.json schemes.<s>.timed.dram, filled by the Dram module (Dram::report):
// totals, per region, latency, queue, per channel (AT: queue and backlog; banked:
// per bank), the backlog (AT), the bank load (banked), the controller and energy.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "StatsFields.h"
#include "WaitStats.h"

namespace grug {

struct DramRegionReport {
    uint64_t bytes = 0;
    double gbps = 0;
    template <class V> void fields(V& v)
    {
        v("bytes", bytes);
        v("gbps", gbps);
    }
};

// One channel's backlog (AT): requests waiting for its controller queue.
struct DramChannelBacklogReport {
    uint64_t requests = 0, waited = 0;
    double waitMeanNs = 0, waitMaxNs = 0, mean = 0;
    template <class V> void fields(V& v)
    {
        v("requests", requests);
        v("waited", waited);
        v("wait_mean_ns", waitMeanNs);
        v("wait_max_ns", waitMaxNs);
        v("mean", mean);
    }
};

struct DramBankReport {
    uint64_t bursts = 0, rowHits = 0, rowMisses = 0, rowEmpties = 0;
    template <class V> void fields(V& v)
    {
        v("bursts", bursts);
        v("row_hits", rowHits);
        v("row_misses", rowMisses);
        v("row_empties", rowEmpties);
    }
};

struct DramChannelReport {
    uint64_t bytes = 0;
    double bandwidthGbps = 0, percentOfPeak = 0;
    uint64_t requests = 0, bursts = 0;
    double dataBusUtilisation = 0, rowHitRate = 0;
    uint64_t bankConflicts = 0;
    double meanLatencyNs = 0;        // AT: entry into the channel queue -> last beat; LT: arrival -> last beat
    std::optional<double> queueMean; // AT
    std::optional<DramChannelBacklogReport> backlog;  // AT
    std::optional<std::vector<DramBankReport>> banks; // banked model
    template <class V> void fields(V& v)
    {
        v("bytes", bytes);
        v("bandwidth_gbps", bandwidthGbps);
        v("percent_of_peak", percentOfPeak);
        v("requests", requests);
        v("bursts", bursts);
        v("data_bus_utilisation", dataBusUtilisation);
        v("row_hit_rate", rowHitRate);
        v("bank_conflicts", bankConflicts);
        v("mean_latency_ns", meanLatencyNs);
        v("queue_mean", queueMean);
        v("backlog", backlog);
        v("banks", banks);
    }
};

struct DramBacklogReport {
    std::string organisation; // "per_channel" or "shared"
    double waitMeanNs = 0, mean = 0;
    template <class V> void fields(V& v)
    {
        v("organisation", organisation);
        v("wait_mean_ns", waitMeanNs);
        v("mean", mean);
    }
};

struct DramHotBankReport {
    uint64_t channel = 0, bank = 0, bursts = 0;
    double share = 0;
    std::map<std::string, uint64_t> byRegion; // bursts
    template <class V> void fields(V& v)
    {
        v("channel", channel);
        v("bank", bank);
        v("bursts", bursts);
        v("share", share);
        v("by_region", byRegion);
    }
};

// The banks by bursts requested (banked model).
struct DramBanksReport {
    uint64_t count = 0, used = 0, burstsRequested = 0;
    double maxOverMean = 0;
    std::vector<DramHotBankReport> hottest;
    template <class V> void fields(V& v)
    {
        v("count", count);
        v("used", used);
        v("bursts_requested", burstsRequested);
        v("max_over_mean", maxOverMean);
        v("hottest", hottest);
    }
};

struct DramControllerReport {
    std::string model; // "queued" (AT) or "reservation" (LT)
    uint64_t bursts = 0, rowHits = 0, rowMisses = 0, rowEmpties = 0;
    double rowHitRate = 0;
    uint64_t bankConflicts = 0;
    double meanQueueDelayNs = 0, maxQueueDelayNs = 0, meanLatencyNs = 0, dataBusUtilisation = 0;
    uint64_t refreshes = 0;
    template <class V> void fields(V& v)
    {
        v("model", model);
        v("bursts", bursts);
        v("row_hits", rowHits);
        v("row_misses", rowMisses);
        v("row_empties", rowEmpties);
        v("row_hit_rate", rowHitRate);
        v("bank_conflicts", bankConflicts);
        v("mean_queue_delay_ns", meanQueueDelayNs);
        v("max_queue_delay_ns", maxQueueDelayNs);
        v("mean_latency_ns", meanLatencyNs);
        v("data_bus_utilisation", dataBusUtilisation);
        v("refreshes", refreshes);
    }
};

// Energy by the IDD method (DramEnergy.h), the parts and their power.
struct DramEnergyPartsReport {
    double activatePj = 0, readPj = 0, refreshPj = 0, activeStandbyPj = 0, prechargedStandbyPj = 0;
    double totalPj = 0, averagePowerMw = 0;
    template <class V> void parts(V& v)
    {
        v("activate_pj", activatePj);
        v("read_pj", readPj);
        v("refresh_pj", refreshPj);
        v("active_standby_pj", activeStandbyPj);
        v("precharged_standby_pj", prechargedStandbyPj);
        v("total_pj", totalPj);
        v("average_power_mw", averagePowerMw);
    }
};

struct DramChannelEnergyReport : DramEnergyPartsReport {
    uint64_t activates = 0;
    double activeNs = 0;
    template <class V> void fields(V& v)
    {
        parts(v);
        v("activates", activates);
        v("active_ns", activeNs);
    }
};

struct DramEnergyReport : DramEnergyPartsReport {
    std::string method;
    std::optional<std::vector<DramChannelEnergyReport>> channels; // banked model
    template <class V> void fields(V& v)
    {
        parts(v);
        v("method", method);
        v("channels", channels);
    }
};

struct DramReport {
    uint64_t bytes = 0;
    double bandwidthGbps = 0, peakGbps = 0, percentOfPeak = 0;
    std::map<std::string, DramRegionReport> byRegion; // regions with bytes
    WaitReport latency;
    double queueMean = 0;
    uint64_t queueMax = 0;
    std::vector<double> bandwidthSeriesGbps, queueSeries; // per stats window
    DramEnergyReport energy;
    std::vector<DramChannelReport> channels;
    std::optional<DramBacklogReport> backlog; // AT
    std::optional<DramBanksReport> banks;     // banked model
    DramControllerReport controller;
    template <class V> void fields(V& v)
    {
        v("bytes", bytes);
        v("bandwidth_gbps", bandwidthGbps);
        v("peak_gbps", peakGbps);
        v("percent_of_peak", percentOfPeak);
        v("by_region", byRegion);
        v("latency", latency);
        v("queue_mean", queueMean);
        v("queue_max", queueMax);
        v("bandwidth_series_gbps", bandwidthSeriesGbps);
        v("queue_series", queueSeries);
        v("energy", energy);
        v("channels", channels);
        v("backlog", backlog);
        v("banks", banks);
        v("controller", controller);
    }
};

} // namespace grug
