#include "image/Layout.h"

namespace grug {

namespace {
const char* const kNames[kRegionCount] = {"kd_nodes",   "kd_leaf_lists",   "triangles",
                                          "grug_nodes", "grug_leaf_lists", "grug_records",
                                          "hash_table", "table_bricks",    "table_cells"};
}

const char* regionName(Region r)
{
    return kNames[int(r)];
}

bool regionFromName(const std::string& name, Region& out)
{
    for (int i = 0; i < kRegionCount; ++i)
        if (name == kNames[i]) {
            out = Region(i);
            return true;
        }
    return false;
}

} // namespace grug
