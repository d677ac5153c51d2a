// The approximately-timed DRAM as its port sees it: requests wait in a backlog in
// front of the channel queues and enter the controller model (DramModel) once every
// channel they touch has queue room. Two backlogs (dram.backlog):
//   per_channel (default): a request is split into its pieces, one per channel it
//     touches (as a memory crossbar splits a request over its partitions), and each
//     channel admits its pieces in arrival order as its queue frees. A request for an
//     idle channel never waits behind one for a busy channel; it completes when its
//     last piece has been read.
//   shared: one FIFO for all channels, head of line (a request whose channels are
//     full holds every request behind it), as DRAMsim3's trace reader feeds its
//     controller.
// Time moves only when the caller says so; the next moment anything can happen is
// nextEventPs(), computed as data. The Dram module (SystemC) and `grugsim dram
// replay` both drive this one class. No SystemC.
#pragma once

#include <cstdint>
#include <deque>
#include <vector>

#include "DramConfig.h"
#include "DramModel.h"
#include "DramTypes.h"

namespace grug {

// Requests (pieces) that waited in the backlog for one channel (a request for several
// channels counts in each): admitted, how many waited at all, total and longest wait (arrival -> admission, 0 for a
// request that entered at once). totalWaitPs / elapsed is the mean number waiting.
struct DramBacklogStats {
    uint64_t admitted = 0, waited = 0, totalWaitPs = 0, maxWaitPs = 0;
};

class DramFrontEnd {
public:
    explicit DramFrontEnd(const DramConfig& cfg);

    // r.arrivalPs is the arrival at the DRAM; r.id is unique among outstanding requests.
    void push(const DramRequest& r);
    // Moves arrived requests, in order (per channel or shared, above), into the
    // controller while it has room. The model sees the admission time as the request's
    // arrival (its latency counts from there; the backlog's wait is the caller's to add).
    void admit(uint64_t nowPs);
    // Commits every command up to nowPs; completions are appended in (finish, id) order.
    void advance(uint64_t nowPs, std::vector<DramCompletion>& done) { m_model.advanceTo(nowPs, done); }
    // admit, advance, admit: room freed now takes the next waiting requests now.
    void step(uint64_t nowPs, std::vector<DramCompletion>& done);
    // The next model event, or the next arrival of a request still to come; kNeverPs
    // when idle. A request that has arrived waits for queue room, which frees only at
    // a model event.
    uint64_t nextEventPs(uint64_t nowPs) const;

    const DramModel& model() const { return m_model; }
    size_t backlog() const { return m_perChannel ? m_waitingPieces : m_backlog.size(); } // requests (pieces)
    bool perChannel() const { return m_perChannel; }
    // One entry per channel (one in all for the fixed model).
    const std::vector<DramBacklogStats>& backlogStats() const { return m_backlogStats; }

private:
    struct Waiting {
        DramRequest req;
        uint64_t channels = 0; // bit c: the request has a burst in channel c
    };
    void count(uint64_t channels, uint64_t waitPs);

    DramModel m_model;
    bool m_perChannel;
    std::deque<Waiting> m_backlog;                 // shared
    std::vector<std::deque<DramRequest>> m_queues; // per_channel: the pieces of each channel
    size_t m_waitingPieces = 0;
    std::vector<DramBacklogStats> m_backlogStats;
};

} // namespace grug
