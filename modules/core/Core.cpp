#include "Core.h"

#include <algorithm>

#include "Sequencer.h"

namespace grug {

using namespace sc_core;

Core::Core(const sc_module_name& name, TimedMode mode, uint64_t quantumPs, const CoreTiming& timing,
           const CoreEngine::KernelFactory& make, RaySource& rays)
    : sc_module(name), iSocket("iSocket"), m_mode(mode), m_quantumPs(quantumPs), m_engine(timing, make, rays),
      m_source(rays)
{
    // Secondary rays spawned anywhere in the machine wake this core's idle slots.
    rays.onMore([this](uint64_t t) {
        m_engine.wake(std::max(t, nowPs()));
        if (m_mode == TimedMode::At)
            Sequencer::get().now(m_decision);
        else
            m_wakeEvent.notify(sc_core::SC_ZERO_TIME);
    });
    iSocket.register_nb_transport_bw(this, &Core::nbBw);
    if (timing.grug)
        m_unit = std::make_unique<GrugUnit>("grug", [this](tlm::tlm_generic_payload& p) { onResponse(p); });
    m_engine.begin(); // slots take their first rays in core order: deterministic
    if (mode == TimedMode::At) {
        m_decision = Sequencer::get().add(Sequencer::kCore, [this] { issueMethod(); });
        Sequencer::get().at(m_decision, 0);
    } else {
        SC_THREAD(ltThread);
    }
}

Core::~Core() = default;

// The payload of the engine's next issue, taken from the pool, sent at issuePs.
tlm::tlm_generic_payload* Core::issued(const CoreEngine::Issue& is, uint64_t issuePs)
{
    tlm::tlm_generic_payload* p = m_pool.get(is.req.addr, is.req.bytes);
    TxnInfo& t = info(*p);
    t.slot = is.slot;
    t.region = is.req.region;
    t.issuePs = issuePs;
    m_engine.issued(is.slot);
    return p;
}

void Core::issueMethod()
{
    const uint64_t now = nowPs();
    // Responses of this instant in slot order, whichever path delivered them first.
    std::sort(m_inbox.begin(), m_inbox.end(),
              [](tlm::tlm_generic_payload* a, tlm::tlm_generic_payload* b) { return info(*a).slot < info(*b).slot; });
    for (tlm::tlm_generic_payload* p : m_inbox) {
        m_engine.respond(info(*p).slot, now, p->get_data_ptr());
        m_pool.put(p);
    }
    m_inbox.clear();
    m_engine.prune(now);
    CoreEngine::Issue is;
    while (m_engine.peek(is) && is.timePs <= now) {
        tlm::tlm_generic_payload* p = issued(is, now);
        traceSet(slotsWaiting, ++m_waiting);
        if (is.table) {
            m_unit->lookupAt(*p);
        } else {
            tlm::tlm_phase ph = tlm::BEGIN_REQ;
            sc_time d = SC_ZERO_TIME;
            iSocket->nb_transport_fw(*p, ph, d);
        }
    }
    if (m_engine.peek(is)) Sequencer::get().at(m_decision, is.timePs);
}

tlm::tlm_sync_enum Core::nbBw(tlm::tlm_generic_payload& p, tlm::tlm_phase& ph, sc_time&)
{
    if (ph != tlm::BEGIN_RESP) return tlm::TLM_ACCEPTED;
    onResponse(p);
    return tlm::TLM_COMPLETED;
}

void Core::onResponse(tlm::tlm_generic_payload& p)
{
    traceSet(slotsWaiting, --m_waiting);
    m_inbox.push_back(&p); // the engine takes it in this instant's issue decision
    Sequencer::get().now(m_decision);
}

namespace {

// tlm_utils::tlm_quantumkeeper's rules in integer picoseconds: the same sync points
// (the next multiple of the quantum after the kernel's time at a reset), the same
// waits, without an sc_time conversion and a kernel call per request.
class QuantumKeeper {
public:
    explicit QuantumKeeper(uint64_t quantumPs) : m_quantum(quantumPs) { reset(); }
    // The kernel's time: it moves only in sync() (or another wait of the thread).
    uint64_t now() const { return m_now; }
    void set(uint64_t localPs) { m_local = localPs; }
    bool needSync() const { return m_now + m_local >= m_next; }
    void sync()
    {
        sc_core::wait(ps(m_local));
        reset();
    }
    // After another wait: the kernel's time moved; the sync point stays, as
    // tlm_quantumkeeper's does (the next request then syncs at once).
    void woke() { m_now = nowPs(); }
    void reset()
    {
        m_now = nowPs();
        m_local = 0;
        m_next = m_now + (m_quantum ? m_quantum - m_now % m_quantum : 0);
    }

private:
    uint64_t m_quantum, m_now = 0, m_local = 0, m_next = 0;
};

} // namespace

void Core::ltThread()
{
    QuantumKeeper qk(m_quantumPs);
    CoreEngine::Issue is;
    for (;;) {
        if (!m_engine.peek(is)) {
            if (m_source.exhausted()) break;
            qk.sync(); // other cores may wake our slots meanwhile: look again before sleeping
            if (m_engine.peek(is) || m_source.exhausted()) continue;
            wait(m_wakeEvent); // other cores may still spawn secondary rays
            qk.woke();
            continue;
        }
        // The core's local time is the issue time; it may run ahead of the kernel by a quantum.
        const uint64_t now = qk.now();
        m_engine.prune(now);
        const uint64_t issue = std::max(is.timePs, now);
        tlm::tlm_generic_payload* p = issued(is, issue);
        sc_time d = ps(issue - now);
        if (is.table)
            m_unit->lookupLt(*p, d);
        else
            iSocket->b_transport(*p, d);
        m_engine.respond(is.slot, now + uint64_t(d.value()), p->get_data_ptr());
        m_pool.put(p);
        qk.set(issue - now);
        if (qk.needSync()) qk.sync();
    }
}

} // namespace grug
