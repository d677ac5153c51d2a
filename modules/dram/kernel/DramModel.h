// The whole DRAM as the rest of the machine sees it: an AddressDecoder and its
// channels (banked model), or one FixedDram pipe (fixed model), behind one
// event-as-data API. A request spanning channels is split per channel and
// completes when its last piece does. No SystemC.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include "AddressDecoder.h"
#include "DramChannel.h"
#include "DramConfig.h"
#include "DramStats.h"
#include "DramTypes.h"
#include "FixedDram.h"

namespace grug {

class DramModel {
public:
    explicit DramModel(const DramConfig& cfg);

    // Room for a request of `bytes` at addr in every channel it touches.
    bool canAccept(uint64_t addr, uint32_t bytes = 1) const;
    void enqueue(const DramRequest& r);
    // Per-channel admission (DramFrontEnd): open(r) registers a request, then each
    // channel it touches takes its piece with enqueuePiece(r, c) on its own, r.arrivalPs
    // being that piece's entry. The completion's arrivalPs is the first piece's entry.
    // channelMask(r): bit c set when r has a burst in channel c (banked model).
    uint64_t channelMask(uint64_t addr, uint32_t bytes) const;
    void open(const DramRequest& r);
    void enqueuePiece(const DramRequest& r, uint32_t channel);
    uint64_t nextEventPs() const;
    // Completions are appended in (finish, id) order.
    void advanceTo(uint64_t nowPs, std::vector<DramCompletion>& done);

    const DramConfig& config() const { return m_cfg; }
    const AddressDecoder& decoder() const { return m_decoder; }
    uint32_t channelCount() const { return uint32_t(m_channels.size()); }
    const DramChannel& channel(uint32_t c) const { return *m_channels.at(c); }
    // Sum over channels, except reads and latency, which count whole requests.
    DramStats stats() const;
    double peakBytesPerSecond() const { return m_cfg.peakBytesPerSecond(); }
    size_t outstanding() const { return m_open.size(); }

private:
    struct Open {
        uint32_t piecesLeft = 0;
        uint64_t finishPs = 0;
        uint64_t firstEntryPs = kNeverPs;
    };

    DramConfig m_cfg;
    AddressDecoder m_decoder;
    std::vector<std::unique_ptr<DramChannel>> m_channels;
    std::unique_ptr<FixedDram> m_fixed;
    std::map<uint64_t, Open> m_open; // banked requests by id, until their last piece
    std::vector<DramCompletion> m_scratch;
    DramStats m_requestStats; // reads and latency per whole request
    std::vector<DramAddress> m_pieceScratch;
};

} // namespace grug
