// The interconnect between the requesters (cores, and the table memory when the
// table lives in DRAM) and DRAM, as a SystemC module: sockets, payload event queues
// and the Sequencer's decisions. Every rule (arbitration, latency, response busy
// time, LT bookings) and every counter is InterconnectKernel's (kernel/).
#pragma once

#include <tlm_utils/multi_passthrough_target_socket.h>
#include <tlm_utils/peq_with_cb_and_phase.h>
#include <tlm_utils/simple_initiator_socket.h>

#include "InterconnectKernel.h"
#include "Txn.h"

namespace grug {

class Interconnect : public sc_core::sc_module {
public:
    tlm_utils::multi_passthrough_target_socket<Interconnect> tSocket;
    tlm_utils::simple_initiator_socket<Interconnect> iSocket;

    SC_HAS_PROCESS(Interconnect);
    Interconnect(const sc_core::sc_module_name& name, const InterconnectConfig& cfg, uint32_t requesters);

    InterconnectReport report(uint64_t endPs) const { return m_kernel.report(endPs); }
    int reqQueueDepth = 0; // traced by reference (sc_trace) for VCD

private:
    tlm::tlm_sync_enum nbFw(int id, tlm::tlm_generic_payload& p, tlm::tlm_phase& ph, sc_core::sc_time& d);
    tlm::tlm_sync_enum nbBw(tlm::tlm_generic_payload& p, tlm::tlm_phase& ph, sc_core::sc_time& d);
    void bTransport(int id, tlm::tlm_generic_payload& p, sc_core::sc_time& d);
    void arbitrateMethod();
    void respondMethod();
    void downstreamCb(tlm::tlm_generic_payload& p, const tlm::tlm_phase& ph);
    void upstreamCb(tlm::tlm_generic_payload& p, const tlm::tlm_phase& ph);

    InterconnectKernel m_kernel;
    uint32_t m_arbDecision = 0, m_respDecision = 0; // AT decisions (Sequencer)
    tlm_utils::peq_with_cb_and_phase<Interconnect> m_downPeq, m_upPeq;
};

} // namespace grug
