// The DRAM alone, open loop: a request trace replayed into the approximately-timed
// controller (DramFrontEnd: each request enters at its time, or waits in the one
// backlog while its channel queues are full) or into the loosely-timed reservation
// model, in arrival order. What `grugsim dram replay` runs. No SystemC.
#pragma once

#include <cstdint>
#include <vector>

#include "DramConfig.h"
#include "DramEnergy.h"
#include "DramStats.h"
#include "DramTrace.h"

namespace grug {

struct ReplayRequest {
    uint64_t addr = 0;
    uint32_t bytes = 0;
    uint64_t arrivalPs = 0;
};

// Trace lines -> requests. A grugsim trace writes a request of several bursts as
// consecutive lines at one cycle, burst after burst; with maxRequestBytes above one
// burst such lines join into one request of at most the bursts such a request can
// span (joinsPrevious), except at splitLines (sorted line numbers, from the trace's
// sidecar: requests that met by chance). maxRequestBytes <= burstBytes: one request
// per line (DRAMsim3's reading). Lines must be sorted by cycle (InputError naming the
// line otherwise).
std::vector<ReplayRequest> requestsFromTrace(const std::vector<DramTraceLine>& lines, const DramConfig& cfg,
                                             uint32_t maxRequestBytes, const std::string& path,
                                             const std::vector<uint64_t>& splitLines = {});

struct DramReplayResult {
    std::vector<uint64_t> latencyPs;    // per request: arrival -> last data beat (backlog included)
    std::vector<uint64_t> controllerPs; // per request: entry into the controller -> last beat (AT only)
    uint64_t enteredAtArrival = 0;      // AT: requests that found room and entered when they arrived
    uint64_t firstArrivalPs = 0, lastFinishPs = 0;
    uint64_t bytes = 0; // moved on the data buses (whole bursts)
    DramStats stats;    // the whole device
    std::vector<DramStats> channels;
    std::vector<std::vector<DramBankCounts>> banks; // [channel][bank]
    std::vector<uint64_t> activePs;                 // per channel: a bank open or refreshing, up to lastFinishPs
};

DramReplayResult replayAt(const DramConfig& cfg, const std::vector<ReplayRequest>& reqs);
DramReplayResult replayLt(const DramConfig& cfg, const std::vector<ReplayRequest>& reqs);

// Energy of a replay per channel (IDD method over [0, lastFinishPs)).
std::vector<DramEnergyPj> replayEnergy(const DramConfig& cfg, const DramReplayResult& r);

struct LatencySummary {
    uint64_t count = 0;
    double meanPs = 0;
    uint64_t p50Ps = 0, p99Ps = 0, maxPs = 0; // nearest rank
};
LatencySummary summariseLatency(std::vector<uint64_t> ps);

} // namespace grug
