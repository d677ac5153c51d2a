// A cache (SystemC) in front of a memory: per-core L1 (core -> L1 -> interconnect),
// shared L2 (interconnect -> L2 -> DRAM) or the table cache (table memory -> table
// cache -> interconnect). Its timing is CacheModel's (cache/kernel); it holds tags
// only and serves the bytes of a request from the memory image, as the DRAM does.
// A miss fetches the whole line (clipped to the region holding it) downstream as a
// request of its own, with the region of the access that missed.
//   at: a Sequencer decision (rank memory) takes the fills and then the requests of
//       the instant in arrival order; hits answer hitPs later, misses and merges when
//       their fill arrives; a miss that finds every MSHR busy waits for one (FIFO).
//   lt: b_transport looks up the tags and books the MSHRs at once (CacheModel::lt*).
#pragma once

#include <deque>
#include <vector>

#include <tlm_utils/peq_with_cb_and_phase.h>
#include <tlm_utils/simple_initiator_socket.h>
#include <tlm_utils/simple_target_socket.h>

#include "CacheModel.h"
#include "CacheReport.h"
#include "Txn.h"
#include "image/MemoryImage.h"

namespace grug {

class Cache : public sc_core::sc_module {
public:
    tlm_utils::simple_target_socket<Cache> tSocket;
    tlm_utils::simple_initiator_socket<Cache> iSocket;

    Cache(const sc_core::sc_module_name& name, const CacheGeometry& g, const MemoryImage& img, bool ltContention,
          uint64_t periodPs);
    const CacheModel& model() const { return m_model; }
    // hits, misses, merges, MSHR stalls, in all and by region.
    CacheReport report() const; // stats.json timed.caches.<level>
    static CacheReport reportOf(const CacheStats& s, const CacheGeometry& g, uint64_t periodPs);

private:
    struct Pending {
        tlm::tlm_generic_payload* p = nullptr;
        uint32_t lines = 0; // lines not yet ready
        uint64_t readyPs = 0;
        bool live = false;
    };
    struct Stalled {
        uint64_t token;
        uint64_t addr; // of the line
    };
    tlm::tlm_sync_enum nbFw(tlm::tlm_generic_payload& p, tlm::tlm_phase& ph, sc_core::sc_time& d);
    tlm::tlm_sync_enum nbBw(tlm::tlm_generic_payload& p, tlm::tlm_phase& ph, sc_core::sc_time& d);
    void bTransport(tlm::tlm_generic_payload& p, sc_core::sc_time& d);
    void decide(); // AT decision (Sequencer)
    void lineAccess(uint64_t token, uint64_t lineAddr, bool retried, uint64_t now);
    void lineReady(uint64_t token, uint64_t readyPs, uint64_t now);
    tlm::tlm_generic_payload* fillPayload(uint64_t lineAddr, Region r, uint32_t& bytes);
    void respondCb(tlm::tlm_generic_payload& p, const tlm::tlm_phase& ph);
    void serve(tlm::tlm_generic_payload& p) const;

    CacheModel m_model;
    const MemoryImage& m_img;
    bool m_ltContention;
    uint64_t m_periodPs;
    TxnPool m_pool; // line fills
    std::vector<Pending> m_pending;
    std::vector<uint64_t> m_freeTokens;
    std::vector<std::pair<uint64_t, tlm::tlm_generic_payload*>> m_inbox; // AT requests (arrival, payload)
    std::vector<tlm::tlm_generic_payload*> m_fills;                      // AT fills arrived
    std::deque<Stalled> m_stalled;
    uint32_t m_decision = 0;
    tlm_utils::peq_with_cb_and_phase<Cache> m_respPeq;
};

} // namespace grug
