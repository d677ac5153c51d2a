// GrUG traversal as a step machine, in the order of the paper's Fig. 4:
//   hash init + DDA init -> hash -> table read (a brick table's non-uniform brick:
//   a second, dependent table read, build/TableEncoding.h) -> group-record read ->
//   subtree walk and intersection within the group (while the DDA runs to the
//   group's exit) -> done-buffer decision -> re-hash of the exit cell -> ...
// It ends with a hit certainly inside the groups visited so far, or when the ray
// leaves the grid or passes tmax. Reads go only through the memory port.
#pragma once

#include "Dda.h"
#include "KdWalker.h"
#include "Kernel.h"
#include "accel/GrugBuilder.h"

namespace grug {

struct GrugKernelConfig {
    GridSpace grid;
    uint32_t marginUnits = 0;
    TableLayout table;      // the table's encoding (ImageConstants::tableLayout())
    uint64_t tableBase = 0; // direct: hash_table; brick: table_bricks
    uint64_t cellsBase = 0; // brick: table_cells
    uint64_t recordBase = 0;
    KdTreeRefs refs; // the GrUG forest and the shared triangles
    Aabb sceneBox;
};

class GrugTraversal final : public Kernel {
public:
    explicit GrugTraversal(const GrugKernelConfig& cfg);
    void start(const Ray& ray, Query q) override;
    bool done() const override { return m_state == State::Done; }
    const MemRequest& request() const override;
    void supply(const uint8_t* data) override;
    const Hit& hit() const override { return m_best; }

    // The start point in grid units (valid after start() on a ray that enters the grid).
    const uint32_t* startUnits() const { return m_q; }

private:
    enum class State : uint8_t { TableRead, CellRead, RecordRead, Walk, Done };
    void requestRecord(uint32_t record);
    void requestTable(const uint32_t cell[3]);
    void afterGroup();
    void runDda(const uint32_t lo[3], const uint32_t hi[3]);

    GrugKernelConfig m_cfg;
    Aabb m_gridBox;
    AabbD m_worldBox; // the grid's exact box (GridSpace::worldBox), once
    double m_marginWorld = 0;
    RayCtx m_ray;
    KdWalker m_walker;
    IntegerDda m_dda;
    DdaExit m_exit;
    float m_tExit = 0;
    float m_tGridExit = 0; // the real ray's exit from the grid box (widened)
    uint32_t m_q[3] = {0, 0, 0};
    uint32_t m_cell[3] = {0, 0, 0}; // the cell being looked up
    MemRequest m_req;
    State m_state = State::Done;
    Hit m_best;
};

} // namespace grug
