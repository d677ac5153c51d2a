// Open-loop replay of a request trace; see DramReplay.h.
#include "DramReplay.h"

#include <algorithm>
#include <cmath>

#include "AddressDecoder.h"
#include "DramFrontEnd.h"
#include "DramReservation.h"
#include "geometry/Error.h"

namespace grug {

std::vector<ReplayRequest> requestsFromTrace(const std::vector<DramTraceLine>& lines, const DramConfig& cfg,
                                             uint32_t maxRequestBytes, const std::string& path,
                                             const std::vector<uint64_t>& splitLines)
{
    const uint64_t burst = cfg.burstBytes, tck = cfg.clockPs();
    const uint64_t maxBursts = maxBurstsOf(maxRequestBytes, burst);
    std::vector<ReplayRequest> out;
    uint64_t bursts = 0;
    size_t split = 0;
    for (size_t i = 0; i < lines.size(); ++i) {
        const DramTraceLine& l = lines[i];
        if (i > 0 && l.cycle < lines[i - 1].cycle)
            throw InputError(path + ":" + std::to_string(l.line) + ": cycle " + std::to_string(l.cycle) +
                             " comes after cycle " + std::to_string(lines[i - 1].cycle) +
                             ": the trace must be sorted by cycle");
        while (split < splitLines.size() && splitLines[split] < l.line) ++split;
        const bool forcedStart = split < splitLines.size() && splitLines[split] == l.line;
        if (i > 0 && !forcedStart && joinsPrevious(lines[i - 1], l, burst, bursts, maxBursts)) {
            out.back().bytes += uint32_t(burst);
            ++bursts;
        } else {
            const uint64_t end = (l.addr / burst + 1) * burst; // to the end of the line's burst
            out.push_back({l.addr, uint32_t(end - l.addr), l.cycle * tck});
            bursts = 1;
        }
    }
    return out;
}

namespace {

void finish(DramReplayResult& r, const std::vector<ReplayRequest>& reqs)
{
    r.firstArrivalPs = reqs.empty() ? 0 : reqs.front().arrivalPs;
    for (const DramStats& c : r.channels) r.stats += c;
    r.bytes = r.stats.bytes;
}

} // namespace

DramReplayResult replayAt(const DramConfig& cfg, const std::vector<ReplayRequest>& reqs)
{
    GRUG_CHECK(cfg.model == DramModelKind::Banked, "replay needs the banked DRAM model");
    DramFrontEnd fe(cfg);
    for (size_t i = 0; i < reqs.size(); ++i) fe.push(DramRequest{i, reqs[i].addr, reqs[i].bytes, reqs[i].arrivalPs, 0});
    DramReplayResult r;
    r.latencyPs.assign(reqs.size(), 0);
    r.controllerPs.assign(reqs.size(), 0);
    std::vector<DramCompletion> done;
    uint64_t now = reqs.empty() ? 0 : reqs.front().arrivalPs;
    size_t finished = 0;
    for (;;) {
        done.clear();
        fe.step(now, done);
        for (const DramCompletion& c : done) {
            r.latencyPs[c.id] = c.finishPs - reqs[c.id].arrivalPs;
            r.controllerPs[c.id] = c.finishPs - c.arrivalPs;
            r.enteredAtArrival += c.arrivalPs == reqs[c.id].arrivalPs;
            r.lastFinishPs = std::max(r.lastFinishPs, c.finishPs);
            ++finished;
        }
        const uint64_t next = fe.nextEventPs(now);
        if (next == kNeverPs) break;
        GRUG_CHECK(next >= now, "DRAM replay time moves back");
        now = next;
    }
    GRUG_CHECK(finished == reqs.size(), "DRAM replay ended with " << reqs.size() - finished << " requests unfinished");
    const DramModel& m = fe.model();
    for (uint32_t c = 0; c < m.channelCount(); ++c) {
        r.channels.push_back(m.channel(c).stats());
        r.banks.push_back(m.channel(c).bankCounts());
    }
    finish(r, reqs);
    r.stats.reads = m.stats().reads; // whole requests, not per-channel pieces
    r.stats.totalLatencyPs = m.stats().totalLatencyPs;
    r.stats.maxLatencyPs = m.stats().maxLatencyPs;
    return r;
}

DramReplayResult replayLt(const DramConfig& cfg, const std::vector<ReplayRequest>& reqs)
{
    GRUG_CHECK(cfg.model == DramModelKind::Banked, "replay needs the banked DRAM model");
    DramReservation res(cfg, true);
    DramReplayResult r;
    r.latencyPs.reserve(reqs.size());
    for (const ReplayRequest& q : reqs) {
        res.prune(q.arrivalPs);
        const uint64_t f = res.reserve(q.addr, q.bytes, q.arrivalPs);
        r.latencyPs.push_back(f - q.arrivalPs);
        r.lastFinishPs = std::max(r.lastFinishPs, f);
    }
    for (uint32_t c = 0; c < cfg.channels; ++c) {
        r.channels.push_back(res.stats(c));
        r.banks.push_back(res.bankCounts(c));
    }
    finish(r, reqs);
    r.stats.reads = reqs.size();
    return r;
}

LatencySummary summariseLatency(std::vector<uint64_t> ps)
{
    LatencySummary s;
    s.count = ps.size();
    if (ps.empty()) return s;
    std::sort(ps.begin(), ps.end());
    long double sum = 0;
    for (uint64_t v : ps) sum += v;
    s.meanPs = double(sum / ps.size());
    const auto rank = [&](double q) { // nearest rank: the ceil(q n)-th smallest
        const size_t k = size_t(std::ceil(q * double(ps.size())));
        return ps[std::min(ps.size(), std::max<size_t>(k, 1)) - 1];
    };
    s.p50Ps = rank(0.50);
    s.p99Ps = rank(0.99);
    s.maxPs = ps.back();
    return s;
}

} // namespace grug
