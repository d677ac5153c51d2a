// The table memory shared by all GrUG units, as a SystemC module: sockets, the
// response event queue and copying the table's bytes. sram: every rule (clock
// edges, banks, ports, latency) and every counter is TableKernel's (kernel/);
// dram: the table is resident in DRAM and lookups are forwarded to the
// interconnect (this module is then one more requester there).
#pragma once

#include <memory>

#include <tlm_utils/multi_passthrough_target_socket.h>
#include <tlm_utils/peq_with_cb_and_phase.h>
#include <tlm_utils/simple_initiator_socket.h>

#include "TableKernel.h"
#include "Txn.h"
#include "image/MemoryImage.h"

namespace grug {

class TableMemory : public sc_core::sc_module {
public:
    tlm_utils::multi_passthrough_target_socket<TableMemory> tSocket; // from the GrUG units
    // To the interconnect; exists only when the table is in DRAM (an unbound socket is an error).
    std::unique_ptr<tlm_utils::simple_initiator_socket<TableMemory>> iSocket;

    TableMemory(const sc_core::sc_module_name& name, const TableMemoryConfig& cfg, const MemoryImage& img,
                uint32_t units);
    TableMemoryReport report() const { return m_kernel.report(); }

private:
    tlm::tlm_sync_enum nbFw(int id, tlm::tlm_generic_payload& p, tlm::tlm_phase& ph, sc_core::sc_time& d);
    tlm::tlm_sync_enum nbBw(tlm::tlm_generic_payload& p, tlm::tlm_phase& ph, sc_core::sc_time& d);
    void bTransport(int id, tlm::tlm_generic_payload& p, sc_core::sc_time& d);
    void copyData(tlm::tlm_generic_payload& p) const; // the table's bytes, and an OK response
    void respondCb(tlm::tlm_generic_payload& p, const tlm::tlm_phase& ph);

    TableKernel m_kernel;
    const MemoryImage& m_img;
    tlm_utils::peq_with_cb_and_phase<TableMemory> m_respPeq;
};

} // namespace grug
