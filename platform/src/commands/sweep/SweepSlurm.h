// The Slurm backend of `grugsim sweep`: one job array whose tasks run
// `grugsim sweep SPEC --out DIR --run-point ID`, the code path a local point takes.
#pragma once

#include <string>
#include <vector>

#include "SweepCommand.h"
#include "SweepRunner.h"

namespace grug::sweep {

// A Slurm job recorded in DIR/slurm/job that is still queued or running, or "".
// When squeue cannot answer, strict throws; otherwise the job is taken as over.
std::string liveSlurmJob(const Layout& L, bool strict);
int slurmSweep(const SweepOptions& opt, const SweepSpec& spec, const std::vector<SweepPoint>& points, const Layout& L);

} // namespace grug::sweep
