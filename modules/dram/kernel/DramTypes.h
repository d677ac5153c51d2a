// The vocabulary shared by the DRAM models: requests in, completions out, the
// commands the timing checker knows, and a decoded address.
#pragma once

#include <cstdint>
#include <limits>

namespace grug {

constexpr uint64_t kNeverPs = std::numeric_limits<uint64_t>::max();

struct DramRequest {
    uint64_t id = 0; // unique among outstanding requests
    uint64_t addr = 0;
    uint32_t bytes = 0;
    uint64_t arrivalPs = 0;
    uint32_t source = 0; // opaque to the DRAM; returned with the completion
};

struct DramCompletion {
    uint64_t id = 0;
    uint32_t source = 0;
    uint64_t arrivalPs = 0;
    uint64_t finishPs = 0; // the last data beat of the last burst has been transferred
};

enum class DramCommand { Act, Rd, Pre, PreAll, Ref };

// column counts bursts within the row.
struct DramAddress {
    uint32_t channel = 0;
    uint32_t bank = 0;
    uint64_t row = 0;
    uint32_t column = 0;
};

inline bool operator==(const DramAddress& a, const DramAddress& b)
{
    return a.channel == b.channel && a.bank == b.bank && a.row == b.row && a.column == b.column;
}

} // namespace grug
