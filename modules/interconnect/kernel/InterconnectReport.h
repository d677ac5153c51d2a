// stats.json schemes.<s>.timed.interconnect, filled by InterconnectKernel::report.
#pragma once

#include <cstdint>
#include <vector>

#include "StatsFields.h"
#include "WaitStats.h"

namespace grug {

struct InterconnectReport {
    uint64_t requests = 0, bytes = 0;
    double bandwidthGbps = 0, peakGbps = 0, utilisation = 0;
    WaitReport requestWait, responseWait;
    double requestQueueMean = 0;
    uint64_t requestQueueMax = 0;
    double responseQueueMean = 0;
    std::vector<double> requestQueueSeries, responseQueueSeries; // per stats window
    std::vector<uint64_t> requestsPerRequester;
    template <class V> void fields(V& v)
    {
        v("requests", requests);
        v("bytes", bytes);
        v("bandwidth_gbps", bandwidthGbps);
        v("peak_gbps", peakGbps);
        v("utilisation", utilisation);
        v("request_wait", requestWait);
        v("response_wait", responseWait);
        v("request_queue_mean", requestQueueMean);
        v("request_queue_max", requestQueueMax);
        v("response_queue_mean", responseQueueMean);
        v("request_queue_series", requestQueueSeries);
        v("response_queue_series", responseQueueSeries);
        v("requests_per_requester", requestsPerRequester);
    }
};

} // namespace grug
