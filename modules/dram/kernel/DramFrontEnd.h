// The approximately-timed DRAM as its port sees it: requests wait in one backlog
// for all channels, in arrival order (head of line, as DRAMsim3's trace reader
// feeds its controller), and enter the controller model (DramModel) once every
// channel they touch has queue room. Time moves only when the caller says so; the
// next moment anything can happen is nextEventPs(), computed as data. The Dram
// module (SystemC) and `grugsim dram replay` both drive this one class. No SystemC.
#pragma once

#include <cstdint>
#include <deque>
#include <vector>

#include "DramConfig.h"
#include "DramModel.h"
#include "DramTypes.h"

namespace grug {

class DramFrontEnd {
public:
    explicit DramFrontEnd(const DramConfig& cfg) : m_model(cfg) {}

    // r.arrivalPs is the arrival at the DRAM; r.id is unique among outstanding requests.
    void push(const DramRequest& r) { m_backlog.push_back(r); }
    // Moves arrived requests, in order, into the controller while it has room. The
    // model sees the admission time as the request's arrival (its latency counts
    // from there; the backlog's wait is the caller's to add).
    void admit(uint64_t nowPs);
    // Commits every command up to nowPs; completions are appended in (finish, id) order.
    void advance(uint64_t nowPs, std::vector<DramCompletion>& done) { m_model.advanceTo(nowPs, done); }
    // admit, advance, admit: room freed now takes the next waiting requests now.
    void step(uint64_t nowPs, std::vector<DramCompletion>& done);
    // The next model event, or the arrival of the backlog's head if it is still to
    // come; kNeverPs when idle. A head that has arrived waits for queue room, which
    // frees only at a model event.
    uint64_t nextEventPs(uint64_t nowPs) const;

    const DramModel& model() const { return m_model; }
    size_t backlog() const { return m_backlog.size(); }

private:
    DramModel m_model;
    std::deque<DramRequest> m_backlog;
};

} // namespace grug
