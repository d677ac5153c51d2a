// DRAM (SystemC): holds the memory image and serves its bytes. Timing comes from
// the SystemC-free models in dram/kernel: in AT the controller model (queues,
// banks, row buffers, FR-FCFS/FCFS) is advanced to each next event it reports;
// in LT the reservation model answers each b_transport at once.
#pragma once

#include <array>
#include <memory>
#include <unordered_map>

#include <tlm_utils/simple_target_socket.h>

#include "DramFrontEnd.h"
#include "DramReport.h"
#include "DramTrace.h"
#include "DramReservation.h"
#include "Txn.h"
#include "WaitStats.h"
#include "image/MemoryImage.h"

namespace grug {

class Dram : public sc_core::sc_module {
public:
    tlm_utils::simple_target_socket<Dram> tSocket;
    int queueDepth = 0; // traced by reference (sc_trace) for VCD

    SC_HAS_PROCESS(Dram);
    Dram(const sc_core::sc_module_name& name, const DramConfig& cfg, bool ltContention, const MemoryImage& img,
         uint64_t windowPs);
    DramReport report(uint64_t endPs) const; // stats.json timed.dram
    // trace.dram: every request that reaches the DRAM, per burst, at its arrival.
    void recordTo(DramTraceRecorder* t) { m_trace = t; }

private:
    tlm::tlm_sync_enum nbFw(tlm::tlm_generic_payload& p, tlm::tlm_phase& ph, sc_core::sc_time& d);
    void bTransport(tlm::tlm_generic_payload& p, sc_core::sc_time& d);
    void controllerMethod(); // an AT decision (Sequencer)
    void serve(tlm::tlm_generic_payload& p);
    DramEnergyReport energyReport(uint64_t endPs, bool at) const;
    DramChannelReport channelReport(uint32_t c, uint64_t endPs, bool at) const;
    void account(const tlm::tlm_generic_payload& p, uint64_t finishPs);
    void countBanks(uint64_t addr, uint32_t bytes, Region region);           // bursts per bank and region
    void countBursts(const std::vector<DramAddress>& bursts, Region region); // already decoded (LT)
    void countBurst(const DramAddress& a, Region region)
    {
        ++m_bankRegionBursts[size_t(a.channel) * m_cfg.banks + a.bank][size_t(region)];
    }
    DramBanksReport banksReport() const;

    DramConfig m_cfg;
    const MemoryImage& m_img;
    DramFrontEnd m_front;                                               // AT: backlog and controller model
    DramReservation m_reservation;                                      // LT
    DramTraceRecorder* m_trace = nullptr;                               // trace.dram, owned by the platform
    std::unordered_map<uint64_t, tlm::tlm_generic_payload*> m_inFlight; // AT: backlog and controller
    uint64_t m_nextId = 1;
    std::vector<DramCompletion> m_done; // scratch for completions
    uint32_t m_decision = 0;
    Occupancy m_occ;
    uint64_t m_windowPs;
    std::vector<uint64_t> m_windowBytes;
    std::array<uint64_t, kRegionCount> m_regionBytes{};
    WaitStats m_latency;
    uint64_t m_clockPs; // the DRAM clock period (DramConfig::clockPs() computes it)
    // Banked model: bursts requested per (channel x banks + bank) and region, at arrival.
    std::vector<std::array<uint64_t, kRegionCount>> m_bankRegionBursts;
};

} // namespace grug
