// What travels on the model's TLM sockets: a generic payload carrying a TxnInfo
// extension (who asked, for which ray slot, which region), taken from a per-
// initiator pool so that many requests can be in flight without allocation.
//
// AT protocol used everywhere (a legal TLM-2.0 base-protocol shortcut): the
// initiator sends BEGIN_REQ; the target accepts it into its queue and returns
// TLM_UPDATED with END_REQ (so requests never block each other on a socket); when
// the data is ready the target sends BEGIN_RESP on the backward path and the
// initiator answers TLM_COMPLETED.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <vector>

#include <systemc>
#include <tlm>

#include "image/Layout.h"

namespace grug {

struct TxnInfo : tlm::tlm_extension<TxnInfo> {
    uint32_t requester = 0; // initiator port index at the interconnect
    uint32_t unit = 0;      // GrUG unit index at the table memory (kept across the interconnect)
    uint32_t slot = 0;      // ray slot of the core
    Region region = Region::KdNodes;
    uint64_t issuePs = 0;       // when the initiator sent it
    uint64_t arrivePs = 0;      // when the current target accepted it (each target overwrites it)
    uint64_t tableArrivePs = 0; // when the table memory accepted it (kept across the interconnect)
    uint32_t poolIndex = 0;     // owner's pool entry

    tlm::tlm_extension_base* clone() const override { return new TxnInfo(*this); }
    void copy_from(const tlm::tlm_extension_base& e) override { *this = static_cast<const TxnInfo&>(e); }
};

// Every payload of the model comes from a TxnPool, which keeps its TxnInfo beside it
// as well as in its extension array: info() is a load, not a library call per hop.
struct TxnPayload : tlm::tlm_generic_payload {
    TxnInfo* txn = nullptr;
};

inline TxnInfo& info(tlm::tlm_generic_payload& p)
{
    return *static_cast<TxnPayload&>(p).txn;
}

inline uint64_t nowPs()
{
    return uint64_t(sc_core::sc_time_stamp().value());
}
// Time values are picoseconds: the kernel's resolution is 1 ps (SystemC's default,
// checked at elaboration), so a value converts without floating point.
inline sc_core::sc_time ps(uint64_t v)
{
    return sc_core::sc_time::from_value(v);
}

// The time window traced variables change in (VCD): outside it they hold still,
// so the trace stays small.
struct TraceWindow {
    uint64_t beginPs = 0, endPs = UINT64_MAX;
};
inline TraceWindow g_traceWindow;
inline void traceSet(int& var, int value)
{
    const uint64_t t = nowPs();
    if (t >= g_traceWindow.beginPs && t < g_traceWindow.endPs) var = value;
}

// Payloads with a data buffer and a TxnInfo, reused; owned by one initiator.
class TxnPool {
public:
    tlm::tlm_generic_payload* get(uint64_t addr, uint32_t bytes)
    {
        Entry* e;
        if (m_free.empty()) {
            m_all.push_back(std::make_unique<Entry>());
            e = m_all.back().get();
            auto* ext = new TxnInfo;
            ext->poolIndex = uint32_t(m_all.size() - 1);
            e->p.set_extension(ext);
            e->p.txn = ext;
        } else {
            e = m_free.back();
            m_free.pop_back();
        }
        if (e->data.size() < bytes) e->data.resize(bytes);
        e->p.set_command(tlm::TLM_READ_COMMAND);
        e->p.set_address(addr);
        e->p.set_data_ptr(e->data.data());
        e->p.set_data_length(bytes);
        e->p.set_streaming_width(bytes);
        e->p.set_byte_enable_ptr(nullptr);
        e->p.set_dmi_allowed(false);
        e->p.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
        return &e->p;
    }
    void put(tlm::tlm_generic_payload* p) { m_free.push_back(m_all[info(*p).poolIndex].get()); }

private:
    struct Entry {
        TxnPayload p;
        std::vector<uint8_t> data;
    };
    std::vector<std::unique_ptr<Entry>> m_all;
    std::vector<Entry*> m_free;
};

} // namespace grug
