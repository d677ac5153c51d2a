// `grugsim sweep SPEC --out DIR`: expands a sweep spec (SweepSpec.h), runs
// every point as its own `grugsim run` process (SystemC allows one simulation
// per process), resumably, and aggregates DIR/results.csv. Backends: `local`
// (N points at a time on this machine) and `slurm` (one job array; each task
// runs `grugsim sweep SPEC --out DIR --run-point ID`, the same code path a
// local point takes). Both write the same DIR layout and the same results.csv.
#pragma once

#include <string>
#include <vector>

namespace grug {

struct SweepOptions {
    std::string self; // this executable, for the child runs
    std::string specFile;
    std::string outDir;
    int jobs = 1;
    bool jobsSet = false; // -j given (slurm: throttles the array to %N)
    bool dryRun = false;
    std::string backend = "local";       // local | slurm
    std::string slurmPartition;          // sbatch --partition
    std::string slurmTime;               // sbatch --time
    std::vector<std::string> sbatchArgs; // passed to sbatch as they are, after grugsim's own
    bool noWait = false;                 // slurm: submit, print the job id, exit 0
    double slurmPollSeconds = 5;         // slurm: squeue polling interval
    size_t slurmMaxArray = 1000;         // slurm: tasks per job array (MaxArraySize is 1001 by default)
    bool slurmMaxArraySet = false;       // given on the command line
    std::string runPoint;                // hidden: run this one point (a Slurm array task)
};

// Returns the process exit code: 0 all points finished, 1 some failed (or, with
// slurm, did not finish). InputError (bad spec, invalid points, bad flags, no
// sbatch) propagates to main (exit 2).
int sweepCommand(const SweepOptions& opt);

} // namespace grug
