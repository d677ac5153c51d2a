// The grugsim command line. User mistakes (InputError) exit with code 2 and a
// plain message; broken model invariants exit with code 70 and say it is a bug.
#include <cstdlib>
#include <iostream>

#include <systemc>

#include <CLI/CLI.hpp>

#include "CacheCommand.h"
#include "DramReplayCommand.h"
#include "LadderCommand.h"
#include "RunCommand.h"
#include "SceneInfo.h"
#include "SweepCommand.h"
#include "geometry/Error.h"

namespace {

// Keep SystemC's banner out of the summary: it is printed when the kernel starts.
const int kQuietBanner = ::setenv("SYSTEMC_DISABLE_COPYRIGHT_MESSAGE", "1", 0);

// A convenience flag is shorthand for one config key.
void keyFlag(CLI::App* app, std::vector<grug::FlagOverride>& to, const std::string& flag, const std::string& key,
             const std::string& help)
{
    app->add_option_function<std::string>(
        flag,
        [&to, flag, key](const std::string& v) {
            to.push_back({flag, key, v});
        },
        help + " (config key " + key + ")");
}

// A flag that takes one value, given more than once (CLI11 says only "At Most 1
// required but received 2"): which flag, and its values. "" when there is none.
std::string duplicateFlag(const CLI::App* app)
{
    for (const CLI::Option* o : app->get_options()) {
        if (o->count() < 2 || o->get_items_expected_max() != 1 || o->get_expected_max() != 1) continue;
        std::string values;
        for (const std::string& v : o->results()) values += (values.empty() ? "" : ", ") + v;
        return o->get_name() + " is given " + std::to_string(o->count()) + " times (" + values + "); give it once";
    }
    for (const CLI::App* sub : app->get_subcommands())
        if (const std::string m = duplicateFlag(sub); !m.empty()) return m;
    return "";
}

// Every command's options and the CLI11 (sub)commands that fill them.
struct Commands {
    grug::RunOptions run;
    grug::DramReplayOptions replay;
    grug::SceneInfoOptions info;
    grug::LadderOptions ladder;
    grug::SweepOptions sweep;
    grug::CacheOptions cache;
    CLI::App *runCmd = nullptr, *replayCmd = nullptr, *ladderCmd = nullptr, *sweepCmd = nullptr;
    CLI::App *sceneInfoCmd = nullptr, *cacheCmd = nullptr, *cacheListCmd = nullptr;
    CLI::Option *sweepJobs = nullptr, *sweepMaxArray = nullptr;
};

void addRunCommand(CLI::App& app, Commands& c)
{
    grug::RunOptions& run = c.run;
    CLI::App* runCmd = c.runCmd =
        app.add_subcommand("run", "Simulate one workload and report reads, hits, timing and images");
    runCmd->add_option("--config,-c", run.configFile, "Experiment config (TOML); see configs/README.md");
    runCmd->add_option("--set", run.sets, "Override any config key: --set core.count=8 (repeatable)");
    keyFlag(runCmd, run.flagOverrides, "--scene", "workload.scene",
            "Scene: a .gltf/.glb file, or proc:<room|terrain|forest|default>[:<triangles>[:<seed>]]; "
            "default: the embedded procedural scene");
    keyFlag(runCmd, run.flagOverrides, "--camera", "workload.camera", "Camera name in the scene");
    keyFlag(runCmd, run.flagOverrides, "--width", "workload.width", "Image width in pixels");
    keyFlag(runCmd, run.flagOverrides, "--height", "workload.height", "Image height in pixels");
    keyFlag(runCmd, run.flagOverrides, "--rays", "workload.rays_file",
            "Read rays from RAYS.csv (ox,oy,oz,dx,dy,dz,tmin,tmax)");
    keyFlag(runCmd, run.flagOverrides, "--scheme", "run.scheme", "Traversal scheme: kd, grug or both");
    keyFlag(runCmd, run.flagOverrides, "--mode", "run.mode", "Fidelity: functional, lt or at");
    keyFlag(runCmd, run.flagOverrides, "--query", "run.query", "closest or any");
    keyFlag(runCmd, run.flagOverrides, "--grid", "build.grug.grid_cells", "GrUG grid cells per axis, a power of two");
    keyFlag(runCmd, run.flagOverrides, "--fixed-bits", "build.grug.fixed_bits", "GrUG fixed-point bits per axis (N)");
    keyFlag(runCmd, run.flagOverrides, "--threshold", "build.grug.threshold", "GrUG threshold criterion");
    keyFlag(runCmd, run.flagOverrides, "--threshold-value", "build.grug.threshold_value",
            "Parameter of the threshold criterion");
    keyFlag(runCmd, run.flagOverrides, "--cores", "core.count", "Number of cores");
    runCmd->add_option("--hits", run.hitsFile, "Write hits to HITS.csv (header ray,prim,t; miss: -1,inf)");
    runCmd->add_option("--out", run.outDir,
                       "Output folder: stats.json, timing.json, config.resolved.toml, frame.exr, PNG previews");
    runCmd->add_option("--cache-dir", run.cacheDir,
                       "Memory-image cache folder (default $GRUG_CACHE_DIR or ~/.cache/grugsim; 'none' disables)");
    runCmd->add_option("-j,--jobs", run.jobs,
                       "Timed runs of several schemes: simulate up to N at once, each in its own process "
                       "(default: one per scheme, up to the CPUs; 1: one after the other). Changes no simulated figure; "
                       "each scheme's wall_seconds is then taken beside the other's")
        ->check(CLI::Range(1, 1024));
    runCmd->add_flag("--quiet,-q", run.quiet, "No summary table and no progress (warnings and errors still print)");
    runCmd->add_flag("--print-config", run.printConfig,
                     "Check the configuration, print it resolved (every key, as config.resolved.toml) and run nothing");
}

void addDramCommand(CLI::App& app, Commands& c)
{
    grug::DramReplayOptions& replay = c.replay;
    CLI::App* dramCmd = app.add_subcommand("dram", "The DRAM model alone: replay a request trace (docs/DRAM.md)");
    dramCmd->require_subcommand(1);
    CLI::App* replayCmd = dramCmd->add_subcommand(
        "replay",
        "Replay a DRAMsim3-format request trace open loop; latency, bandwidth, row hits per channel and bank");
    replayCmd->add_option("trace", replay.trace, "Request trace: 0x<address> READ <cycle> per line")->required();
    replayCmd->add_option("--out,-o", replay.outDir, "Output folder: stats.json")->required();
    replayCmd->add_option("--config,-c", replay.configFile, "Experiment config (TOML) whose [dram] is used");
    replayCmd->add_option("--set", replay.sets, "Override any config key: --set dram.queue_depth=64 (repeatable)");
    replayCmd->add_option("--mode", replay.mode, "at (the controller model) or lt (also AT, as the reference)");
    replayCmd->add_flag("--per-line", replay.perLine, "One request per line (never join a request's bursts)");
    replayCmd->add_flag("--quiet,-q", replay.quiet, "No summary");
    c.replayCmd = replayCmd;
}

void addLadderCommand(CLI::App& app, Commands& c, const char* self)
{
    grug::LadderOptions& ladder = c.ladder;
    ladder.self = self;
    CLI::App* ladderCmd = app.add_subcommand(
        "ladder", "Run one workload on every fidelity rung (functional, lt at several quanta, at) and report "
                  "wall time against the error of every timed figure");
    ladderCmd->add_option("--config,-c", ladder.configFile, "Experiment config (TOML)");
    ladderCmd->add_option("--set", ladder.sets, "Override any config key (repeatable)")->allow_extra_args(false);
    keyFlag(ladderCmd, ladder.flagOverrides, "--scene", "workload.scene", "Scene file or proc: spec");
    keyFlag(ladderCmd, ladder.flagOverrides, "--width", "workload.width", "Image width");
    keyFlag(ladderCmd, ladder.flagOverrides, "--height", "workload.height", "Image height");
    ladderCmd->add_option("--quanta", ladder.quantaNs, "LT quanta in ns (default 1 10 100 1000 10000)");
    ladderCmd->add_option("--out", ladder.outDir, "Output folder: ladder.csv, ladder.json, one folder per rung");
    ladderCmd->add_option("--cache-dir", ladder.cacheDir, "Memory-image cache folder");
    ladderCmd->add_flag("--quiet,-q", ladder.quiet, "No per-rung progress lines");
    c.ladderCmd = ladderCmd;
}

void addSweepCommand(CLI::App& app, Commands& c, const char* self)
{
    grug::SweepOptions& sweep = c.sweep;
    sweep.self = self;
    CLI::App* sweepCmd = app.add_subcommand(
        "sweep", "Run a design-space sweep (configs/sweeps/README.md): one `run` per point, locally or as one "
                 "Slurm job array (docs/sweeps/README.md), resumable, aggregated into DIR/results.csv");
    sweepCmd->add_option("spec", sweep.specFile, "Sweep spec (TOML)")->required();
    sweepCmd->add_option("--out,-o", sweep.outDir, "Output folder: points/<id>/, cache/, results.csv");
    CLI::Option* sweepJobs =
        sweepCmd->add_option("-j,--jobs", sweep.jobs, "Points run at once (slurm: at most N array tasks at once, %N)")
            ->check(CLI::Range(1, 1024));
    sweepCmd->add_flag("--dry-run", sweep.dryRun, "List the points (id and overrides) and exit");
    sweepCmd->add_option("--backend", sweep.backend,
                         "Where points run: local (default; this machine) or slurm (one sbatch job array, then "
                         "wait and aggregate; re-running resubmits only unfinished points)");
    sweepCmd->add_option("--slurm-partition", sweep.slurmPartition, "slurm: sbatch --partition");
    sweepCmd->add_option("--slurm-time", sweep.slurmTime, "slurm: sbatch --time per point (e.g. 00:30:00)");
    sweepCmd
        ->add_option("--sbatch-arg", sweep.sbatchArgs,
                     "slurm: extra sbatch argument, repeatable (e.g. --sbatch-arg=--mem=4G)")
        ->allow_extra_args(false);
    sweepCmd->add_flag("--no-wait", sweep.noWait,
                       "slurm: submit, print the job id and exit 0; re-run the same command to wait and aggregate");
    CLI::Option* sweepMaxArray =
        sweepCmd
            ->add_option("--slurm-max-array", sweep.slurmMaxArray,
                         "slurm: tasks per job array (default 1000, under Slurm's default MaxArraySize); more "
                         "points go in successive arrays")
            ->check(CLI::Range(size_t(1), size_t(1000000)));
    sweepCmd->add_option("--slurm-poll", sweep.slurmPollSeconds, "slurm: seconds between squeue polls (default 5)")
        ->check(CLI::Range(0.1, 3600.0));
    // What a Slurm array task runs: one point, written like a local one.
    sweepCmd->add_option("--run-point", sweep.runPoint, "Run only the point with this id (used by the slurm backend)")
        ->group("");
    c.sweepCmd = sweepCmd;
    c.sweepJobs = sweepJobs;
    c.sweepMaxArray = sweepMaxArray;
}

void addSceneCommand(CLI::App& app, Commands& c)
{
    grug::SceneInfoOptions& info = c.info;
    CLI::App* sceneCmd = app.add_subcommand("scene", "Inspect a scene without simulating it");
    sceneCmd->require_subcommand(1);
    CLI::App* sceneInfoCmd = sceneCmd->add_subcommand(
        "info", "Counts, bounds, cameras, lights and the ray effects (shadows, reflections, refractions, ao) "
                "the scene calls for");
    sceneInfoCmd
        ->add_option("scene", info.scene,
                     "A .gltf/.glb file or proc:<room|terrain|forest|default>[:<triangles>[:<seed>]]")
        ->required();
    sceneInfoCmd->add_option("--config,-c", info.configFile, "Experiment config (TOML); effects.* keys apply");
    // One value per --set, so a --set before the scene does not swallow it.
    sceneInfoCmd->add_option("--set", info.sets, "Override a config key: --set effects.shadows=off (repeatable)")
        ->allow_extra_args(false);
    sceneInfoCmd->add_option("--json", info.jsonOut, "Also write the report as JSON (atomically)");
    c.sceneInfoCmd = sceneInfoCmd;
}

void addCacheCommand(CLI::App& app, Commands& c)
{
    grug::CacheOptions& cache = c.cache;
    CLI::App* cacheCmd = app.add_subcommand(
        "cache", "Show or trim the memory-image cache (size cap: $GRUG_CACHE_MAX_BYTES, default 4G)");
    cacheCmd->require_subcommand(1);
    CLI::App* cacheListCmd =
        cacheCmd->add_subcommand("list", "Each image (scene, build, size, last use) and the total");
    CLI::App* cachePruneCmd = cacheCmd->add_subcommand("prune", "Evict least recently used images down to the cap");
    for (CLI::App* sub : {cacheListCmd, cachePruneCmd})
        sub->add_option("--cache-dir", cache.cacheDir, "Cache folder (default $GRUG_CACHE_DIR or ~/.cache/grugsim)");
    cacheListCmd->add_flag("--long,-l", cache.longFormat, "Also print each image's build parameters");
    cachePruneCmd->add_option("--max", cache.max, "Evict down to SIZE (e.g. 2G) instead of the cap");
    c.cacheCmd = cacheCmd;
    c.cacheListCmd = cacheListCmd;
}

// Runs the command the line named. User mistakes exit 2, broken invariants 70.
int dispatch(Commands& c)
{
    try {
        if (*c.runCmd) return grug::runCommand(c.run);
        if (*c.sceneInfoCmd) return grug::sceneInfoCommand(c.info);
        if (*c.cacheCmd) {
            c.cache.action = *c.cacheListCmd ? "list" : "prune";
            return grug::cacheCommand(c.cache);
        }
        if (*c.ladderCmd) return grug::ladderCommand(c.ladder);
        if (*c.replayCmd) return grug::dramReplayCommand(c.replay);
        if (*c.sweepCmd) {
            c.sweep.jobsSet = c.sweepJobs->count() > 0;
            c.sweep.slurmMaxArraySet = c.sweepMaxArray->count() > 0;
            return grug::sweepCommand(c.sweep);
        }
    } catch (const grug::InputError& e) {
        std::cerr << "grugsim: error: " << e.what() << "\n";
        return 2;
    } catch (const std::logic_error& e) {
        std::cerr << "grugsim: " << e.what() << "\n";
        return 70;
    } catch (const std::exception& e) {
        std::cerr << "grugsim: error: " << e.what() << "\n";
        return 2;
    }
    return 0;
}

} // namespace

// SystemC's library provides main() and calls sc_main(); the kernel is only
// elaborated when a timed mode runs.
int sc_main(int argc, char** argv)
{
    CLI::App app{"grugsim: a transaction-level model of the Group Uniform Grid (GrUG) ray-traversal "
                 "accelerator against a stack kd-tree baseline"};
    app.require_subcommand(1);
    app.set_version_flag("--version", GRUGSIM_VERSION);
    const char* self = argc > 0 ? argv[0] : "grugsim";
    Commands c;
    addRunCommand(app, c);
    addDramCommand(app, c);
    addLadderCommand(app, c, self);
    addSweepCommand(app, c, self);
    addSceneCommand(app, c);
    addCacheCommand(app, c);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (const std::string dup = duplicateFlag(&app); !dup.empty()) {
            std::cerr << "grugsim: error: " << dup << "\n";
            return 2;
        }
        const int rc = app.exit(e);
        return rc == 0 ? 0 : 2;
    }
    return dispatch(c);
}
