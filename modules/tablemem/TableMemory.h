// The table memory shared by all GrUG units. Organisations:
//   sram: on-chip, `banks` banks (entry index modulo banks) each accepting one
//         access per cycle, at most `ports` accesses starting per cycle, fixed
//         latency; requests are served in arrival order.
//   dram: the table is resident in DRAM; lookups go through the interconnect
//         (this module is then one more requester there).
// Waits are recorded per requesting unit. AT and LT apply the same reservation
// rules; in AT requests arrive in time order, so the reservations are exact FCFS.
#pragma once

#include <memory>
#include <vector>

#include <tlm_utils/multi_passthrough_target_socket.h>
#include <tlm_utils/peq_with_cb_and_phase.h>
#include <tlm_utils/simple_initiator_socket.h>

#include "Calendar.h"
#include "Txn.h"
#include "WaitStats.h"
#include "accel/GrugBuilder.h"
#include "image/MemoryImage.h"

namespace grug {

struct TableMemoryConfig {
    bool inDram = false;
    uint64_t periodPs = 1000;
    uint32_t banks = 8;
    uint32_t ports = 2;
    uint32_t latencyCycles = 2;
    uint64_t windowPs = 1000000;
};

class TableMemory : public sc_core::sc_module {
public:
    tlm_utils::multi_passthrough_target_socket<TableMemory> tSocket; // from the GrUG units
    // To the interconnect; exists only when the table is in DRAM (an unbound socket is an error).
    std::unique_ptr<tlm_utils::simple_initiator_socket<TableMemory>> iSocket;

    TableMemory(const sc_core::sc_module_name& name, const TableMemoryConfig& cfg, const MemoryImage& img,
                uint32_t units);
    nlohmann::json stats(uint64_t endPs) const;

private:
    tlm::tlm_sync_enum nbFw(int id, tlm::tlm_generic_payload& p, tlm::tlm_phase& ph, sc_core::sc_time& d);
    tlm::tlm_sync_enum nbBw(tlm::tlm_generic_payload& p, tlm::tlm_phase& ph, sc_core::sc_time& d);
    void bTransport(int id, tlm::tlm_generic_payload& p, sc_core::sc_time& d);
    uint64_t reserve(uint64_t arrivePs, uint64_t addr, uint32_t unit); // AT: in arrival order; data-ready time
    uint64_t reserveLt(uint64_t arrivePs, uint64_t addr, uint32_t unit); // LT: any order, by calendar
    void respondCb(tlm::tlm_generic_payload& p, const tlm::tlm_phase& ph);

    TableMemoryConfig m_cfg;
    const MemoryImage& m_img;
    std::vector<uint64_t> m_bankFreePs, m_portFreePs;
    std::vector<Calendar> m_bankCal, m_portCal;
    tlm_utils::peq_with_cb_and_phase<TableMemory> m_respPeq;
    std::vector<WaitStats> m_waitPerUnit;
    WaitStats m_wait;
    uint64_t m_accesses = 0, m_bankConflicts = 0;
    std::vector<uint64_t> m_perBank;
};

} // namespace grug
