// Internals shared by the kd builder's translation units; not an API.
#pragma once

#include <cstddef>
#include <vector>

#include "accel/KdBuilder.h"

namespace grug::kddetail {

using Ref = KdRef; // clipTriangleBounds(triangle, box of the node that holds the ref)

// What every (sub)build of one tree shares. Read-only while tasks run.
struct Shared {
    const Scene& scene;
    const KdBuildParams& p;
    int maxDepth = 0;
    double margin = 0;
};

struct Fragment {
    std::vector<KdNode> nodes;
    std::vector<uint32_t> leafIndices;
};

// A subtree deferred to a parallel task; `node` is its placeholder in the top fragment.
struct Task {
    uint32_t node = 0;
    AabbD box;
    int depth = 0;
    std::vector<Ref> refs;
};

// Builds the subtree of `refs` (all of them; the vector is consumed) inside `box` at
// `depth` into `out`, in the layout's preorder. deferAt > 0: subtrees with at most that
// many references are not built but recorded in `tasks`, with a placeholder node.
void buildSubtree(const Shared& sh, Fragment& out, std::vector<Ref>& refs, const AabbD& box, int depth,
                  size_t deferAt = 0, std::vector<Task>* tasks = nullptr);

// exactTiny's counts: for each candidate s = cand[k] (k < m), nL[k] = #(lo[j] <= s) and
// nR[k] = #(hi[j] >= s) over j < np (np a multiple of 4). countTiny uses the AVX2 version
// where the CPU has it, else the baseline (SSE2) one; they give the same counts.
void countTiny(const double* lo, const double* hi, size_t np, const double* cand, size_t m, uint32_t* nL, uint32_t* nR);
void countTinyBaseline(const double* lo, const double* hi, size_t np, const double* cand, size_t m, uint32_t* nL,
                       uint32_t* nR);
void countTinyAvx2(const double* lo, const double* hi, size_t np, const double* cand, size_t m, uint32_t* nL,
                   uint32_t* nR); // only where countTinyAvx2Available()
bool countTinyAvx2Available();

} // namespace grug::kddetail
