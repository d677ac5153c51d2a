// SystemC test harnesses: an initiator that sends reads at chosen times and
// records when each answer arrives, and a fixed-latency memory target.
#pragma once

#include <cstring>
#include <vector>

#include <tlm_utils/peq_with_cb_and_phase.h>
#include <tlm_utils/simple_initiator_socket.h>
#include <tlm_utils/simple_target_socket.h>

#include "Txn.h"

namespace grug::test {

struct HarnessRead {
    uint64_t atPs;
    uint64_t addr;
    uint32_t bytes;
    Region region = Region::KdNodes;
};

class TestInitiator : public sc_core::sc_module {
public:
    tlm_utils::simple_initiator_socket<TestInitiator> socket;
    std::vector<uint64_t> donePs;           // per read, when its response arrived
    std::vector<std::vector<uint8_t>> data; // per read, the bytes returned

    SC_HAS_PROCESS(TestInitiator);
    TestInitiator(const sc_core::sc_module_name& n, std::vector<HarnessRead> reads, bool lt = false)
        : sc_module(n), socket("socket"), m_reads(std::move(reads)), m_lt(lt)
    {
        donePs.assign(m_reads.size(), 0);
        data.resize(m_reads.size());
        socket.register_nb_transport_bw(this, &TestInitiator::nbBw);
        SC_THREAD(run);
    }

private:
    void run()
    {
        for (size_t i = 0; i < m_reads.size(); ++i) {
            const HarnessRead& r = m_reads[i];
            if (r.atPs > nowPs()) wait(ps(r.atPs - nowPs()));
            tlm::tlm_generic_payload* p = m_pool.get(r.addr, r.bytes);
            TxnInfo& t = info(*p);
            t.slot = uint32_t(i);
            t.region = r.region;
            t.issuePs = nowPs();
            if (m_lt) {
                sc_core::sc_time d = sc_core::SC_ZERO_TIME;
                socket->b_transport(*p, d);
                record(*p, nowPs() + uint64_t(d.value()));
            } else {
                tlm::tlm_phase ph = tlm::BEGIN_REQ;
                sc_core::sc_time d = sc_core::SC_ZERO_TIME;
                socket->nb_transport_fw(*p, ph, d);
            }
        }
    }
    void record(tlm::tlm_generic_payload& p, uint64_t when)
    {
        const uint32_t i = info(p).slot;
        donePs[i] = when;
        data[i].assign(p.get_data_ptr(), p.get_data_ptr() + p.get_data_length());
        m_pool.put(&p);
    }
    tlm::tlm_sync_enum nbBw(tlm::tlm_generic_payload& p, tlm::tlm_phase& ph, sc_core::sc_time&)
    {
        if (ph != tlm::BEGIN_RESP) return tlm::TLM_ACCEPTED;
        record(p, nowPs());
        return tlm::TLM_COMPLETED;
    }

    std::vector<HarnessRead> m_reads;
    bool m_lt;
    TxnPool m_pool;
};

// Answers every read after a fixed latency with bytes equal to (address + i) & 0xff.
class FixedTarget : public sc_core::sc_module {
public:
    tlm_utils::simple_target_socket<FixedTarget> socket;
    uint64_t latencyPs;
    uint64_t requests = 0;

    FixedTarget(const sc_core::sc_module_name& n, uint64_t latency)
        : sc_module(n), socket("socket"), latencyPs(latency), m_peq(this, &FixedTarget::respond)
    {
        socket.register_nb_transport_fw(this, &FixedTarget::nbFw);
        socket.register_b_transport(this, &FixedTarget::bTransport);
    }

private:
    static void fill(tlm::tlm_generic_payload& p)
    {
        for (uint32_t i = 0; i < p.get_data_length(); ++i) p.get_data_ptr()[i] = uint8_t(p.get_address() + i);
        p.set_response_status(tlm::TLM_OK_RESPONSE);
    }
    tlm::tlm_sync_enum nbFw(tlm::tlm_generic_payload& p, tlm::tlm_phase& ph, sc_core::sc_time& d)
    {
        ++requests;
        fill(p);
        m_peq.notify(p, tlm::BEGIN_RESP, d + ps(latencyPs));
        ph = tlm::END_REQ;
        return tlm::TLM_UPDATED;
    }
    void respond(tlm::tlm_generic_payload& p, const tlm::tlm_phase&)
    {
        tlm::tlm_phase ph = tlm::BEGIN_RESP;
        sc_core::sc_time d = sc_core::SC_ZERO_TIME;
        socket->nb_transport_bw(p, ph, d);
    }
    void bTransport(tlm::tlm_generic_payload& p, sc_core::sc_time& d)
    {
        ++requests;
        fill(p);
        d += ps(latencyPs);
    }
    tlm_utils::peq_with_cb_and_phase<FixedTarget> m_peq;
};

} // namespace grug::test
