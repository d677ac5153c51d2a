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
      m_occ(windowPs), m_windowPs(windowPs), m_clockPs(cfg.clockPs())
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
    for (uint64_t i = 0; i < n; ++i) countBurst(d.decode(base + i * d.burstBytes()), region);
}

void Dram::countBursts(const std::vector<DramAddress>& bursts, Region region)
{
    if (m_bankRegionBursts.empty()) return;
    for (const DramAddress& a : bursts) countBurst(a, region);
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
    m_latency.add(finishPs - t.arrivePs, m_clockPs);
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
    countBursts(m_reservation.bursts(), info(p).region); // decoded once, by the reservation
    if (m_trace) m_trace->record(p.get_address(), p.get_data_length(), arrive);
    serve(p);
    account(p, finish);
    d = ps(finish - now);
}

namespace {

template <class R> R energyParts(const DramEnergyPj& e, uint64_t endPs)
{
    const double seconds = double(endPs) * 1e-12;
    R r;
    r.activatePj = e.activate;
    r.readPj = e.read;
    r.refreshPj = e.refresh;
    r.activeStandbyPj = e.activeStandby;
    r.prechargedStandbyPj = e.prechargedStandby;
    r.totalPj = e.total();
    r.averagePowerMw = seconds > 0 ? e.total() * 1e-12 / seconds * 1e3 : 0.0;
    return r;
}

} // namespace

// The IDD method per channel (DramEnergy.h): command counts from the controller (AT)
// or the reservations (LT), residency from their bank-open intervals.
DramEnergyReport Dram::energyReport(uint64_t endPs, bool at) const
{
    if (m_cfg.model == DramModelKind::Fixed) {
        uint64_t bytes = 0;
        for (uint64_t b : m_regionBytes) bytes += b;
        DramEnergyPj e;
        e.read = double(bytes) * m_cfg.power.pjPerByte;
        DramEnergyReport r = energyParts<DramEnergyReport>(e, endPs);
        r.method = "fixed model: bytes x dram.power.pj_per_byte";
        return r;
    }
    const bool residency = at || m_reservation.contention();
    DramEnergyPj total;
    std::vector<DramChannelEnergyReport> channels;
    for (uint32_t c = 0; c < m_front.model().channelCount(); ++c) {
        const DramStats s = at ? m_front.model().channel(c).stats() : m_reservation.stats(c);
        DramActivity a;
        a.activates = s.rowMisses + s.rowEmpties; // every miss or empty opened its row with one ACT
        a.readBursts = s.bursts;
        a.refreshes = s.refreshes;
        if (residency) {
            a.activePs =
                at ? m_front.model().channel(c).activeResidencyPs(endPs) : m_reservation.activeResidencyPs(c, endPs);
            a.prechargedPs = endPs - std::min(endPs, a.activePs);
        }
        const DramEnergyPj e = dramEnergy(m_cfg.power, m_cfg, a);
        total += e;
        DramChannelEnergyReport cr = energyParts<DramChannelEnergyReport>(e, endPs);
        cr.activates = a.activates;
        cr.activeNs = double(a.activePs) * 1e-3;
        channels.push_back(cr);
    }
    DramEnergyReport r = energyParts<DramEnergyReport>(total, endPs);
    r.method = residency ? "IDD: activates, read bursts, refreshes, active and precharged standby (docs/ENERGY.md)"
                         : "IDD without standby: lt.contention = false keeps no bank state over time";
    r.channels = channels;
    return r;
}

// The banks by bursts requested (counted at arrival, so the same in AT and LT for the
// same requests): how evenly the load spreads, and the hottest banks with the regions
// that make them hot.
DramBanksReport Dram::banksReport() const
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
    DramBanksReport r;
    for (uint64_t l : load) r.used += l > 0;
    for (size_t k = 0; k < std::min<size_t>(8, n); ++k) {
        const size_t i = order[k];
        if (!load[i]) break;
        DramHotBankReport h;
        h.channel = i / m_cfg.banks;
        h.bank = i % m_cfg.banks;
        h.bursts = load[i];
        h.share = sum ? double(load[i]) / double(sum) : 0.0;
        for (int g = 0; g < kRegionCount; ++g)
            if (m_bankRegionBursts[i][size_t(g)]) h.byRegion[regionName(Region(g))] = m_bankRegionBursts[i][size_t(g)];
        r.hottest.push_back(h);
    }
    r.count = n;
    r.burstsRequested = sum;
    r.maxOverMean = mean > 0 ? double(load[order[0]]) / mean : 0.0;
    return r;
}

DramChannelReport Dram::channelReport(uint32_t c, uint64_t endPs, bool at) const
{
    const double seconds = double(endPs) * 1e-12;
    const double chPeak = m_cfg.channelPeakBytesPerSecond();
    const DramStats st = at ? m_front.model().channel(c).stats() : m_reservation.stats(c);
    const double g = seconds > 0 ? double(st.bytes) / seconds * 1e-9 : 0.0;
    const uint64_t outcomes = st.rowHits + st.rowMisses + st.rowEmpties;
    DramChannelReport r;
    r.bytes = st.bytes;
    r.bandwidthGbps = g;
    r.percentOfPeak = chPeak > 0 ? 100.0 * g * 1e9 / chPeak : 0.0;
    r.requests = st.reads;
    r.bursts = st.bursts;
    r.dataBusUtilisation = endPs ? double(st.dataBusBusyPs) / double(endPs) : 0.0;
    r.rowHitRate = outcomes ? double(st.rowHits) / double(outcomes) : 0.0;
    r.bankConflicts = st.bankConflicts;
    r.meanLatencyNs = st.reads ? double(st.totalLatencyPs) / double(st.reads) * 1e-3 : 0.0;
    if (at) {
        const DramBacklogStats& b = m_front.backlogStats().at(c);
        // The channel's controller queue (entry -> last burst read), and the requests
        // waiting in the backlog for this channel (arrival -> entry), as time averages.
        r.queueMean = endPs ? double(st.queueOccupancyPs) / double(endPs) : 0.0;
        r.backlog = DramChannelBacklogReport{
            b.admitted, b.waited, b.admitted ? double(b.totalWaitPs) / double(b.admitted) * 1e-3 : 0.0,
            double(b.maxWaitPs) * 1e-3, endPs ? double(b.totalWaitPs) / double(endPs) : 0.0};
    }
    if (m_cfg.model == DramModelKind::Banked) {
        r.banks.emplace();
        for (const DramBankCounts& k : at ? m_front.model().channel(c).bankCounts() : m_reservation.bankCounts(c))
            r.banks->push_back({k.bursts, k.rowHits, k.rowMisses, k.rowEmpties});
    }
    return r;
}

DramReport Dram::report(uint64_t endPs) const
{
    const double seconds = double(endPs) * 1e-12;
    DramReport r;
    for (int i = 0; i < kRegionCount; ++i) {
        const uint64_t b = m_regionBytes[size_t(i)];
        r.bytes += b;
        if (b) r.byRegion[regionName(Region(i))] = {b, seconds > 0 ? double(b) / seconds * 1e-9 : 0.0};
    }
    const double peak = m_front.model().peakBytesPerSecond();
    r.bandwidthGbps = seconds > 0 ? double(r.bytes) / seconds * 1e-9 : 0.0;
    r.peakGbps = peak * 1e-9;
    r.percentOfPeak = peak > 0 ? 100.0 * r.bandwidthGbps * 1e9 / peak : 0.0;
    r.latency = m_latency.report();
    r.queueMean = m_occ.mean(endPs);
    r.queueMax = m_occ.max();
    for (uint64_t b : m_windowBytes) r.bandwidthSeriesGbps.push_back(double(b) / (double(m_windowPs) * 1e-12) * 1e-9);
    r.queueSeries = m_occ.windows();
    // Controller figures: the queued model in AT, the reservation model in LT.
    const bool at = m_front.model().stats().reads > 0;
    uint64_t backlogWaitPs = 0, backlogAdmitted = 0;
    for (uint32_t c = 0; c < m_front.model().channelCount(); ++c) {
        r.channels.push_back(channelReport(c, endPs, at));
        if (!at) continue;
        backlogWaitPs += m_front.backlogStats().at(c).totalWaitPs;
        backlogAdmitted += m_front.backlogStats().at(c).admitted;
    }
    r.energy = energyReport(endPs, at);
    if (at)
        r.backlog = DramBacklogReport{m_front.perChannel() ? "per_channel" : "shared",
                                      backlogAdmitted ? double(backlogWaitPs) / double(backlogAdmitted) * 1e-3 : 0.0,
                                      endPs ? double(backlogWaitPs) / double(endPs) : 0.0};
    if (!m_bankRegionBursts.empty()) r.banks = banksReport();
    const DramStats st = at ? m_front.model().stats() : m_reservation.stats();
    const uint64_t bursts = st.rowHits + st.rowMisses + st.rowEmpties;
    DramControllerReport& k = r.controller;
    k.model = at ? "queued" : "reservation";
    k.bursts = st.bursts;
    k.rowHits = st.rowHits;
    k.rowMisses = st.rowMisses;
    k.rowEmpties = st.rowEmpties;
    k.rowHitRate = bursts ? double(st.rowHits) / double(bursts) : 0.0;
    k.bankConflicts = st.bankConflicts;
    k.meanQueueDelayNs = st.reads ? double(st.totalQueueDelayPs) / double(st.reads) * 1e-3 : 0.0;
    k.maxQueueDelayNs = double(st.maxQueueDelayPs) * 1e-3;
    k.meanLatencyNs = st.reads ? double(st.totalLatencyPs) / double(st.reads) * 1e-3 : 0.0;
    k.dataBusUtilisation =
        endPs && !r.channels.empty() ? double(st.dataBusBusyPs) / double(endPs) / double(r.channels.size()) : 0.0;
    k.refreshes = st.refreshes;
    return r;
}

} // namespace grug
