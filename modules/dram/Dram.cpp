#include "Dram.h"

#include <algorithm>
#include <cstring>
#include <numeric>

#include "DramEnergy.h"
#include "Sequencer.h"

namespace grug {

using namespace sc_core;

Dram::Dram(const sc_module_name& name, const DramConfig& cfg, bool ltContention, const MemoryImage& img,
           uint64_t windowPs)
    : sc_module(name), tSocket("tSocket"), m_cfg(cfg), m_img(img), m_front(cfg), m_reservation(cfg, ltContention),
      m_occ(windowPs), m_windowPs(windowPs)
{
    tSocket.register_nb_transport_fw(this, &Dram::nbFw);
    tSocket.register_b_transport(this, &Dram::bTransport);
    m_decision = Sequencer::get().add(Sequencer::kMemory, [this] { controllerMethod(); });
    if (m_cfg.model == DramModelKind::Banked) m_bankRegionBursts.resize(size_t(m_cfg.channels) * m_cfg.banks);
}

void Dram::countBanks(uint64_t addr, uint32_t bytes, Region region)
{
    if (m_bankRegionBursts.empty()) return;
    const AddressDecoder& d = m_front.model().decoder();
    const uint64_t base = d.burstBase(addr), n = d.burstCount(addr, std::max<uint32_t>(bytes, 1));
    for (uint64_t i = 0; i < n; ++i) {
        const DramAddress a = d.decode(base + i * d.burstBytes());
        ++m_bankRegionBursts[size_t(a.channel) * m_cfg.banks + a.bank][size_t(region)];
    }
}

void Dram::serve(tlm::tlm_generic_payload& p)
{
    std::memcpy(p.get_data_ptr(), m_img.atAddress(p.get_address(), p.get_data_length()), p.get_data_length());
    p.set_response_status(tlm::TLM_OK_RESPONSE);
}

void Dram::account(const tlm::tlm_generic_payload& p, uint64_t finishPs)
{
    const TxnInfo& t = info(const_cast<tlm::tlm_generic_payload&>(p));
    m_regionBytes[int(t.region)] += p.get_data_length();
    if (m_windowPs) {
        const size_t w = size_t(finishPs / m_windowPs);
        if (m_windowBytes.size() <= w) m_windowBytes.resize(w + 1, 0);
        m_windowBytes[w] += p.get_data_length();
    }
    m_latency.add(finishPs - t.arrivePs, m_cfg.clockPs());
}

tlm::tlm_sync_enum Dram::nbFw(tlm::tlm_generic_payload& p, tlm::tlm_phase& ph, sc_time& d)
{
    if (ph != tlm::BEGIN_REQ) return tlm::TLM_COMPLETED;
    info(p).arrivePs = nowPs() + uint64_t(d.value());
    const uint64_t id = m_nextId++;
    m_inFlight[id] = &p;
    m_front.push(DramRequest{id, p.get_address(), p.get_data_length(), info(p).arrivePs, info(p).requester});
    countBanks(p.get_address(), p.get_data_length(), info(p).region);
    if (m_trace) m_trace->record(p.get_address(), p.get_data_length(), info(p).arrivePs);
    m_occ.change(nowPs(), +1);
    traceSet(queueDepth, int(m_occ.level()));
    Sequencer::get().at(m_decision, info(p).arrivePs);
    ph = tlm::END_REQ;
    return tlm::TLM_UPDATED;
}

void Dram::controllerMethod()
{
    const uint64_t now = nowPs();
    m_front.admit(now);
    std::vector<DramCompletion>& done = m_done;
    done.clear();
    m_front.advance(now, done);
    for (const DramCompletion& c : done) {
        tlm::tlm_generic_payload* p = m_inFlight.at(c.id);
        m_inFlight.erase(c.id);
        serve(*p);
        account(*p, now);
        m_occ.change(now, -1);
        traceSet(queueDepth, int(m_occ.level()));
        tlm::tlm_phase ph = tlm::BEGIN_RESP;
        sc_time zero = SC_ZERO_TIME;
        tSocket->nb_transport_bw(*p, ph, zero);
    }
    // Queue space freed by the bursts read now takes the next waiting requests now.
    m_front.admit(now);
    done.clear();
    const uint64_t next = m_front.nextEventPs(now);
    if (next != kNeverPs) Sequencer::get().at(m_decision, next);
}

void Dram::bTransport(tlm::tlm_generic_payload& p, sc_time& d)
{
    const uint64_t now = nowPs();
    const uint64_t arrive = now + uint64_t(d.value());
    info(p).arrivePs = arrive;
    m_reservation.prune(now); // no core's local time is behind the kernel's
    const uint64_t finish = m_reservation.reserve(p.get_address(), p.get_data_length(), arrive);
    countBanks(p.get_address(), p.get_data_length(), info(p).region);
    if (m_trace) m_trace->record(p.get_address(), p.get_data_length(), arrive);
    serve(p);
    account(p, finish);
    d = ps(finish - now);
}

// The IDD method per channel (DramEnergy.h): command counts from the controller (AT)
// or the reservations (LT), residency from their bank-open intervals.
nlohmann::json Dram::energyJson(uint64_t endPs, bool at) const
{
    const auto out = [endPs](const DramEnergyPj& e) {
        const double seconds = double(endPs) * 1e-12;
        return nlohmann::json{{"activate_pj", e.activate},
                              {"read_pj", e.read},
                              {"refresh_pj", e.refresh},
                              {"active_standby_pj", e.activeStandby},
                              {"precharged_standby_pj", e.prechargedStandby},
                              {"total_pj", e.total()},
                              {"average_power_mw", seconds > 0 ? e.total() * 1e-12 / seconds * 1e3 : 0.0}};
    };
    if (m_cfg.model == DramModelKind::Fixed) {
        uint64_t bytes = 0;
        for (uint64_t b : m_regionBytes) bytes += b;
        DramEnergyPj e;
        e.read = double(bytes) * m_cfg.power.pjPerByte;
        nlohmann::json j = out(e);
        j["method"] = "fixed model: bytes x dram.power.pj_per_byte";
        return j;
    }
    const bool residency = at || m_reservation.contention();
    DramEnergyPj total;
    nlohmann::json channels = nlohmann::json::array();
    for (uint32_t c = 0; c < m_front.model().channelCount(); ++c) {
        const DramStats s = at ? m_front.model().channel(c).stats() : m_reservation.stats(c);
        DramActivity a;
        a.activates = s.rowMisses + s.rowEmpties; // every miss or empty opened its row with one ACT
        a.readBursts = s.bursts;
        a.refreshes = s.refreshes;
        if (residency) {
            a.activePs = at ? m_front.model().channel(c).activeResidencyPs(endPs) : m_reservation.activeResidencyPs(c, endPs);
            a.prechargedPs = endPs - std::min(endPs, a.activePs);
        }
        const DramEnergyPj e = dramEnergy(m_cfg.power, m_cfg, a);
        total += e;
        nlohmann::json cj = out(e);
        cj["activates"] = a.activates;
        cj["active_ns"] = double(a.activePs) * 1e-3;
        channels.push_back(cj);
    }
    nlohmann::json j = out(total);
    j["method"] = residency ? "IDD: activates, read bursts, refreshes, active and precharged standby (docs/ENERGY.md)"
                            : "IDD without standby: lt.contention = false keeps no bank state over time";
    j["channels"] = channels;
    return j;
}

// The banks by bursts requested (counted at arrival, so the same in AT and LT for the
// same requests): how evenly the load spreads, and the hottest banks with the regions
// that make them hot.
nlohmann::json Dram::bankJson() const
{
    const size_t n = m_bankRegionBursts.size();
    std::vector<uint64_t> load(n, 0);
    for (size_t i = 0; i < n; ++i)
        for (uint64_t b : m_bankRegionBursts[i]) load[i] += b;
    const uint64_t sum = std::accumulate(load.begin(), load.end(), uint64_t(0));
    std::vector<size_t> order(n);
    std::iota(order.begin(), order.end(), size_t(0));
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return load[a] > load[b]; });
    const double mean = n ? double(sum) / double(n) : 0.0;
    size_t used = 0;
    for (uint64_t l : load) used += l > 0;
    nlohmann::json hottest = nlohmann::json::array();
    for (size_t k = 0; k < std::min<size_t>(8, n); ++k) {
        const size_t i = order[k];
        if (!load[i]) break;
        nlohmann::json regions = nlohmann::json::object();
        for (int r = 0; r < kRegionCount; ++r)
            if (m_bankRegionBursts[i][size_t(r)]) regions[regionName(Region(r))] = m_bankRegionBursts[i][size_t(r)];
        hottest.push_back({{"channel", i / m_cfg.banks},
                           {"bank", i % m_cfg.banks},
                           {"bursts", load[i]},
                           {"share", sum ? double(load[i]) / double(sum) : 0.0},
                           {"by_region", regions}});
    }
    return {{"count", n},
            {"used", used},
            {"bursts_requested", sum},
            {"max_over_mean", mean > 0 ? double(load[order[0]]) / mean : 0.0},
            {"hottest", hottest}};
}

nlohmann::json Dram::stats(uint64_t endPs) const
{
    const double seconds = double(endPs) * 1e-12;
    uint64_t bytes = 0;
    nlohmann::json regions = nlohmann::json::object();
    for (int i = 0; i < kRegionCount; ++i) {
        bytes += m_regionBytes[size_t(i)];
        if (m_regionBytes[size_t(i)])
            regions[regionName(Region(i))] = {{"bytes", m_regionBytes[size_t(i)]},
                                              {"gbps", seconds > 0 ? double(m_regionBytes[size_t(i)]) / seconds * 1e-9 : 0.0}};
    }
    const double peak = m_front.model().peakBytesPerSecond();
    const double gbps = seconds > 0 ? double(bytes) / seconds * 1e-9 : 0.0;
    std::vector<double> series;
    for (uint64_t b : m_windowBytes) series.push_back(double(b) / (double(m_windowPs) * 1e-12) * 1e-9);
    nlohmann::json j = {{"bytes", bytes},
                        {"bandwidth_gbps", gbps},
                        {"peak_gbps", peak * 1e-9},
                        {"percent_of_peak", peak > 0 ? 100.0 * gbps * 1e9 / peak : 0.0},
                        {"by_region", regions},
                        {"latency", m_latency.json()},
                        {"queue_mean", m_occ.mean(endPs)},
                        {"queue_max", m_occ.max()},
                        {"bandwidth_series_gbps", series},
                        {"queue_series", m_occ.windows()}};
    // Controller figures: the queued model in AT, the reservation model in LT.
    const bool at = m_front.model().stats().reads > 0;
    nlohmann::json channels = nlohmann::json::array();
    const double chPeak = m_cfg.channelPeakBytesPerSecond();
    uint64_t backlogWaitPs = 0, backlogAdmitted = 0;
    for (uint32_t c = 0; c < m_front.model().channelCount(); ++c) {
        const DramStats st = at ? m_front.model().channel(c).stats() : m_reservation.stats(c);
        const double g = seconds > 0 ? double(st.bytes) / seconds * 1e-9 : 0.0;
        const uint64_t outcomes = st.rowHits + st.rowMisses + st.rowEmpties;
        nlohmann::json cj = {{"bytes", st.bytes},
                             {"bandwidth_gbps", g},
                             {"percent_of_peak", chPeak > 0 ? 100.0 * g * 1e9 / chPeak : 0.0},
                             {"requests", st.reads},
                             {"bursts", st.bursts},
                             {"data_bus_utilisation", endPs ? double(st.dataBusBusyPs) / double(endPs) : 0.0},
                             {"row_hit_rate", outcomes ? double(st.rowHits) / double(outcomes) : 0.0},
                             {"bank_conflicts", st.bankConflicts},
                             // AT: entry into the channel queue -> last beat; LT: arrival -> last beat
                             {"mean_latency_ns", st.reads ? double(st.totalLatencyPs) / double(st.reads) * 1e-3 : 0.0}};
        if (at) {
            const DramBacklogStats& b = m_front.backlogStats().at(c);
            backlogWaitPs += b.totalWaitPs;
            backlogAdmitted += b.admitted;
            // The channel's controller queue (entry -> last burst read), and the requests
            // waiting in the backlog for this channel (arrival -> entry), as time averages.
            cj["queue_mean"] = endPs ? double(st.queueOccupancyPs) / double(endPs) : 0.0;
            cj["backlog"] = {{"requests", b.admitted},
                             {"waited", b.waited},
                             {"wait_mean_ns", b.admitted ? double(b.totalWaitPs) / double(b.admitted) * 1e-3 : 0.0},
                             {"wait_max_ns", double(b.maxWaitPs) * 1e-3},
                             {"mean", endPs ? double(b.totalWaitPs) / double(endPs) : 0.0}};
        }
        if (m_cfg.model == DramModelKind::Banked) {
            const std::vector<DramBankCounts> banks =
                at ? m_front.model().channel(c).bankCounts() : m_reservation.bankCounts(c);
            nlohmann::json bj = nlohmann::json::array();
            for (const DramBankCounts& k : banks)
                bj.push_back({{"bursts", k.bursts}, {"row_hits", k.rowHits}, {"row_misses", k.rowMisses},
                              {"row_empties", k.rowEmpties}});
            cj["banks"] = bj;
        }
        channels.push_back(cj);
    }
    const DramStats st = at ? m_front.model().stats() : m_reservation.stats();
    j["energy"] = energyJson(endPs, at);
    const uint64_t bursts = st.rowHits + st.rowMisses + st.rowEmpties;
    j["channels"] = channels;
    if (at)
        j["backlog"] = {{"organisation", m_front.perChannel() ? "per_channel" : "shared"},
                        {"wait_mean_ns", backlogAdmitted ? double(backlogWaitPs) / double(backlogAdmitted) * 1e-3 : 0.0},
                        {"mean", endPs ? double(backlogWaitPs) / double(endPs) : 0.0}};
    if (!m_bankRegionBursts.empty()) j["banks"] = bankJson();
    j["controller"] = {{"model", at ? "queued" : "reservation"},
                       {"bursts", st.bursts},
                       {"row_hits", st.rowHits},
                       {"row_misses", st.rowMisses},
                       {"row_empties", st.rowEmpties},
                       {"row_hit_rate", bursts ? double(st.rowHits) / double(bursts) : 0.0},
                       {"bank_conflicts", st.bankConflicts},
                       {"mean_queue_delay_ns", st.reads ? double(st.totalQueueDelayPs) / double(st.reads) * 1e-3 : 0.0},
                       {"max_queue_delay_ns", double(st.maxQueueDelayPs) * 1e-3},
                       {"mean_latency_ns", st.reads ? double(st.totalLatencyPs) / double(st.reads) * 1e-3 : 0.0},
                       {"data_bus_utilisation",
                        endPs && !channels.empty() ? double(st.dataBusBusyPs) / double(endPs) / double(channels.size()) : 0.0},
                       {"refreshes", st.refreshes}};
    return j;
}

} // namespace grug
