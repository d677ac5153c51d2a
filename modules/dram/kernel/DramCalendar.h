// The loosely-timed banked DRAM with contention: bookings on calendars, in any call
// order. Loosely-timed cores run up to a quantum apart, so a request with an earlier
// time is often booked after a later one. A "busy until" per bank and per data bus
// (the first reservation model) queued it behind every later booking: the whole
// channel behaved as a strict in-order controller, and the error grew with the
// quantum. Here each bank keeps a timeline of row epochs and each channel a calendar
// of data-bus slots, and a burst takes the best of
//   (a) a row hit in an epoch of its row that is open when it arrives (or opens after
//       it arrives: it would be queued then, and FR-FCFS serves row hits first);
//       the next epoch's bookings are not moved for it (they are answered already),
//       so the bank may be over-committed by a few bursts there;
//   (b) a new epoch (PRE of the row before if it is open, ACT, RD) in a gap of the
//       bank's timeline that is long enough, or after its last epoch;
// with its RD on the earliest free data-bus slot (the data bus is never
// over-committed). Already-booked bursts never move.
// Same rules as BankState: ACT->RD tRCD, ACT->PRE tRAS, RD->PRE tRdToPre, PRE->ACT tRP;
// RD->data tCL, data tBurst per burst. All-bank refresh is an epoch in every bank
// every tREFI (after the banks close, tRFC long). No command bus. No SystemC.
// The rules between banks hold against every booking, before or after in time:
// RD->RD tCCD_S on the bus calendar (slots max(tBurst, tCCD_S) long) and tCCD_L on a
// calendar per bank group; ACT->ACT tRRD_S and tRRD_L on ACT calendars per channel
// and per group; at most four ACTs in any tFAW window, against the channel's ACTs.
#pragma once

#include <cstdint>
#include <vector>

#include "Calendar.h"
#include "DramConfig.h"
#include "DramStats.h"
#include "DramTypes.h"
#include "IntervalUnion.h"

namespace grug {

class DramCalendar {
public:
    DramCalendar(const DramConfig& cfg);

    // Books one burst arriving at t (on the clock grid) of request `request`. Closed
    // page: bursts of one request to one row share an epoch, and the last of them
    // (autoPre) closes it. Returns when its data has been transferred.
    uint64_t book(const DramAddress& a, uint64_t request, bool autoPre, uint64_t t, DramStats& st);

    // Nothing will be booked before t any more: forget what cannot matter.
    void prune(uint64_t t);

    const std::vector<DramBankCounts>& bankCounts(uint32_t channel) const { return m_channels.at(channel).counts; }
    // Time in [0, endPs) with a row open or a refresh running in the channel, from
    // the booked epochs (the active-standby residency of the energy model).
    uint64_t activeResidencyPs(uint32_t channel, uint64_t endPs) const;

    // Epochs currently kept, over all banks (bounded by about a quantum's bookings).
    size_t epochs() const;

private:
    static constexpr uint64_t kOpen = ~uint64_t(0);
    struct Epoch {
        uint64_t row = 0;
        uint64_t arrival = 0; // of the request that opened it
        uint64_t act = 0;
        uint64_t minPre = 0;  // max(act + tRAS, last RD + tBurst)
        uint64_t pre = kOpen; // booked PRE, or kOpen for a bank's last epoch left open
        uint64_t owner = 0;   // request that opened it (closed page: hits only from it)
        bool refresh = false;
    };
    struct Channel {
        std::vector<std::vector<Epoch>> banks; // per bank, sorted by act
        Calendar bus;                          // data-bus slots, [rd, rd + tRdToRd)
        std::vector<Calendar> groupRd;         // tCCD_L > tRdToRd: [rd, rd + tRdToRdBg)
        Calendar act;                          // tRRD_S: [act, act + tRRD_S)
        std::vector<Calendar> groupAct;        // tRRD_L > tRRD_S: [act, act + tRRD_L)
        std::vector<uint64_t> acts;            // tFAW: booked ACT times, sorted
        std::vector<DramBankCounts> counts;    // per bank
        IntervalUnion active;                  // epochs pruned away
        uint64_t nextRefresh = 0;
    };
    void ensureRefresh(Channel& ch, uint64_t upTo, DramStats& st);
    // [act, close) of an epoch: a refresh lasts tRFC; an open row until `end`.
    uint64_t closeOf(const Epoch& e, uint64_t end) const { return e.refresh ? e.act + m_t.tRfc : std::min(e.pre, end); }
    // Earliest RD >= t on the bus and the bank group's read calendar.
    uint64_t readSlot(const Channel& ch, uint32_t group, uint64_t t) const;
    // Earliest ACT >= t that keeps tRRD_S/L and tFAW with every booked ACT.
    uint64_t actSlot(const Channel& ch, uint32_t group, uint64_t t) const;
    // tFAW: 0 when an ACT at t keeps every five-ACT window at least tFAW long, else
    // the first time the ACT may move to (the earliest other ACT of a short window + tFAW).
    uint64_t fawConflict(const Channel& ch, uint64_t t) const;
    void bookRead(Channel& ch, uint32_t group, uint64_t rd);
    void bookAct(Channel& ch, uint32_t group, uint64_t act);

    DramConfig m_cfg;
    DramTimingPs m_t;
    bool m_openPage;
    bool m_groupRd;  // tCCD_L exceeds the any-bank read spacing
    bool m_actRules; // tRRD_S, tRRD_L or tFAW is on
    bool m_groupAct; // tRRD_L exceeds tRRD_S
    std::vector<Channel> m_channels;
    uint64_t m_nextPrune = 0;
};

} // namespace grug
