// The grugsim command line. User mistakes (InputError) exit with code 2 and a
// plain message; broken model invariants exit with code 70 and say it is a bug.
#include <iostream>

#include <CLI/CLI.hpp>

#include "RunCommand.h"
#include "geometry/Error.h"

int main(int argc, char** argv)
{
    CLI::App app{"grugsim: a transaction-level model of the Group Uniform Grid (GrUG) ray-traversal "
                 "accelerator against a stack kd-tree baseline"};
    app.require_subcommand(1);
    app.set_version_flag("--version", GRUGSIM_VERSION);

    grug::RunOptions run;
    CLI::App* runCmd = app.add_subcommand("run", "Simulate one workload and report reads, hits and images");
    runCmd->add_option("--scene", run.scene,
                       "Scene: a .gltf/.glb file, or proc:<room|terrain|forest|default>[:<triangles>[:<seed>]]; "
                       "default: the embedded procedural scene");
    runCmd->add_option("--camera", run.camera, "Camera name in the scene (default: the first, else auto-framed)");
    runCmd->add_option("--width", run.width, "Image width in pixels (camera rays)");
    runCmd->add_option("--height", run.height, "Image height in pixels (camera rays)");
    runCmd->add_option("--rays", run.raysFile, "Read rays from RAYS.csv (header ox,oy,oz,dx,dy,dz,tmin,tmax)");
    runCmd->add_option("--hits", run.hitsFile, "Write hits to HITS.csv (header ray,prim,t; miss: -1,inf)");
    runCmd->add_option("--scheme", run.scheme, "Traversal scheme: kd, grug or both");
    runCmd->add_option("--query", run.query, "closest or any");
    runCmd->add_option("--out", run.outDir, "Output folder for stats.json, frame.exr and PNG previews");
    runCmd->add_option("--cache-dir", run.cacheDir,
                       "Memory-image cache folder (default $GRUG_CACHE_DIR or ~/.cache/grugsim; 'none' disables)");
    runCmd->add_option("--grid", run.gridCells, "GrUG grid cells per axis, a power of two (paper: 512)");
    runCmd->add_option("--fixed-bits", run.fixedBits, "GrUG fixed-point bits per axis (N)");
    runCmd->add_option("--threshold", run.threshold, "GrUG threshold criterion: sah, prims, cells or depth");
    runCmd->add_option("--threshold-value", run.thresholdValue,
                       "Parameter of the threshold criterion (triangles, cells or depth)");
    runCmd->add_option("--margin-units", run.marginUnits, "GrUG group margin in grid units (0: default)");
    runCmd->add_flag("--quiet,-q", run.quiet, "No summary table");

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int rc = app.exit(e);
        return rc == 0 ? 0 : 2;
    }
    try {
        if (*runCmd) return grug::runCommand(run);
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
