// A processor core (SystemC): ray slots driven by CoreEngine, which holds every
// timing rule. The module only moves requests and responses:
//   at: nb_transport; the core's decision (run by the Sequencer) gives the engine
//       the responses of the instant in slot order, then issues what is due;
//   lt: one SC_THREAD per core with b_transport and temporal decoupling: the core
//       runs ahead of simulated time by up to one quantum before it synchronises.
#pragma once

#include <memory>

#include <tlm_utils/simple_initiator_socket.h>

#include "CoreEngine.h"
#include "GrugUnit.h"
#include "Txn.h"

namespace grug {

enum class TimedMode : uint8_t { Lt, At };

class Core : public sc_core::sc_module {
public:
    tlm_utils::simple_initiator_socket<Core> iSocket; // to the interconnect
    int slotsWaiting = 0;                             // traced by reference (sc_trace) for VCD

    SC_HAS_PROCESS(Core);
    Core(const sc_core::sc_module_name& name, TimedMode mode, uint64_t quantumPs, const CoreTiming& timing,
         const CoreEngine::KernelFactory& make, RaySource& rays);
    ~Core() override;

    // The core's GrUG unit, created when the timing says the scheme is GrUG.
    GrugUnit* unit() { return m_unit.get(); }
    const CoreEngine& engine() const { return m_engine; }
    CoreEngine& engine() { return m_engine; }

private:
    void issueMethod(); // AT: responses of the instant, then the issues that are due
    void ltThread();
    tlm::tlm_sync_enum nbBw(tlm::tlm_generic_payload& p, tlm::tlm_phase& ph, sc_core::sc_time& d);
    void onResponse(tlm::tlm_generic_payload& p);
    tlm::tlm_generic_payload* issued(const CoreEngine::Issue& is, uint64_t issuePs);

    TimedMode m_mode;
    uint64_t m_quantumPs;
    CoreEngine m_engine;
    std::unique_ptr<GrugUnit> m_unit;
    TxnPool m_pool;
    RaySource& m_source;
    sc_core::sc_event m_wakeEvent;                  // LT
    uint32_t m_decision = 0;                        // AT issue decision (Sequencer)
    std::vector<tlm::tlm_generic_payload*> m_inbox; // AT responses not yet given to the engine
    int m_waiting = 0;
};

} // namespace grug
