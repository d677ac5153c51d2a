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
    };

    DramConfig m_cfg;
    AddressDecoder m_decoder;
    std::vector<std::unique_ptr<DramChannel>> m_channels;
    std::unique_ptr<FixedDram> m_fixed;
    std::map<uint64_t, Open> m_open; // banked requests by id, until their last piece
    std::vector<DramCompletion> m_scratch;
    DramStats m_requestStats;        // reads and latency per whole request
};

} // namespace grug
