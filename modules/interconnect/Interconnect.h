// The interconnect between the requesters (cores, and the table memory when the
// table lives in DRAM) and DRAM: a request channel that grants one request per
// cycle by arbitration (round robin or fixed priority), a fixed latency each way,
// and a response channel of bytesPerCycle that returns data in FIFO order.
// AT: real queues; LT: the same rules as reservations on gap-filling calendars.
#pragma once

#include <deque>
#include <vector>

#include <tlm_utils/multi_passthrough_target_socket.h>
#include <tlm_utils/peq_with_cb_and_phase.h>
#include <tlm_utils/simple_initiator_socket.h>

#include "Calendar.h"
#include "Txn.h"
#include "WaitStats.h"

namespace grug {

struct InterconnectConfig {
    uint64_t periodPs = 1000;
    uint32_t bytesPerCycle = 64;
    uint32_t latencyCycles = 4;
    bool roundRobin = true;
    bool ltContention = true;
    uint64_t windowPs = 1000000;
};

class Interconnect : public sc_core::sc_module {
public:
    tlm_utils::multi_passthrough_target_socket<Interconnect> tSocket;
    tlm_utils::simple_initiator_socket<Interconnect> iSocket;

    SC_HAS_PROCESS(Interconnect);
    Interconnect(const sc_core::sc_module_name& name, const InterconnectConfig& cfg, uint32_t requesters);

    nlohmann::json stats(uint64_t endPs) const;
    int reqQueueDepth = 0; // traced by reference (sc_trace) for VCD

private:
    tlm::tlm_sync_enum nbFw(int id, tlm::tlm_generic_payload& p, tlm::tlm_phase& ph, sc_core::sc_time& d);
    tlm::tlm_sync_enum nbBw(tlm::tlm_generic_payload& p, tlm::tlm_phase& ph, sc_core::sc_time& d);
    void bTransport(int id, tlm::tlm_generic_payload& p, sc_core::sc_time& d);
    void arbitrateMethod();
    void respondMethod();
    void downstreamCb(tlm::tlm_generic_payload& p, const tlm::tlm_phase& ph);
    void upstreamCb(tlm::tlm_generic_payload& p, const tlm::tlm_phase& ph);
    uint64_t respCycles(const tlm::tlm_generic_payload& p) const;

    InterconnectConfig m_cfg;
    std::vector<std::deque<tlm::tlm_generic_payload*>> m_queues;
    std::deque<tlm::tlm_generic_payload*> m_respQueue;
    uint32_t m_next = 0; // round-robin pointer
    uint64_t m_reqFreePs = 0, m_respFreePs = 0;
    Calendar m_reqCal, m_respCal; // LT bookings (requests arrive out of order there)
    uint32_t m_arbDecision = 0, m_respDecision = 0; // AT decisions (Sequencer)
    tlm_utils::peq_with_cb_and_phase<Interconnect> m_downPeq, m_upPeq;
    WaitStats m_reqWait, m_respWait;
    Occupancy m_reqOcc, m_respOcc;
    uint64_t m_bytes = 0, m_requests = 0, m_respBusyPs = 0;
    std::vector<uint64_t> m_perRequester;
};

} // namespace grug
