# Declares the golden tests once grugsim, gen_rays and embree_check are all known
# (see CMakeLists.txt here for why this runs late). Safe to include more than once.
include_guard(GLOBAL)

set(_golden_src ${CMAKE_CURRENT_LIST_DIR})
set(_golden_bin ${CMAKE_BINARY_DIR}/tests/golden)
file(MAKE_DIRECTORY ${_golden_bin})

if(NOT TARGET grugsim)
  message(STATUS "golden tests: no grugsim target; none declared")
  return()
endif()

# The whole program on a tiny procedural scene against committed brute-force hits and
# curated stats. gen_rays, when built, re-derives the golden hits from the oracle too.
set(_tiny_args --grugsim $<TARGET_FILE:grugsim> --data ${_golden_src}/data --work ${_golden_bin}/work/tiny)
if(TARGET gen_rays)
  list(APPEND _tiny_args --gen-rays $<TARGET_FILE:gen_rays>)
endif()
add_test(NAME golden_tiny COMMAND bash ${_golden_src}/golden_tiny.sh ${_tiny_args})
set_tests_properties(golden_tiny PROPERTIES LABELS "golden" TIMEOUT 300 WORKING_DIRECTORY ${_golden_bin})

# kd-tree hits against Embree on the shared scenes. Skipped (77) when the scenes are
# absent, failed instead under CI=true.
if(TARGET gen_rays AND TARGET embree_check AND embree_FOUND)
  foreach(_scene stanford_bunny cornell_box_spheres sponza_dabrovic conference)
    add_test(NAME golden_embree_${_scene}
      COMMAND bash ${_golden_src}/embree_crosscheck.sh
        --grugsim $<TARGET_FILE:grugsim> --gen-rays $<TARGET_FILE:gen_rays>
        --embree-check $<TARGET_FILE:embree_check> --scenes-dir ${GRUG_SCENES_DIR}
        --scene ${_scene}.glb --n 20000 --work ${_golden_bin}/work/embree_${_scene})
    set_tests_properties(golden_embree_${_scene} PROPERTIES
      LABELS "golden;scenes" SKIP_RETURN_CODE 77 TIMEOUT 900 WORKING_DIRECTORY ${_golden_bin})
  endforeach()
else()
  message(STATUS "golden tests: gen_rays, embree_check or Embree missing; Embree cross-checks not declared")
endif()

# Timed modes against the committed brute-force hits, determinism, sanity of timing.
add_test(NAME golden_modes COMMAND bash ${_golden_src}/golden_modes.sh $<TARGET_FILE:grugsim> ${_golden_src}/data
  ${_golden_bin}/work/modes)
set_tests_properties(golden_modes PROPERTIES LABELS "golden;integration" TIMEOUT 300 WORKING_DIRECTORY ${_golden_bin})

# Bad input: exit code 2, a message naming the fault, nothing half-written.
add_test(NAME golden_cli_errors COMMAND bash ${_golden_src}/cli_errors.sh $<TARGET_FILE:grugsim>
  ${_golden_bin}/work/cli/errors)
set_tests_properties(golden_cli_errors PROPERTIES LABELS "golden" TIMEOUT 300 WORKING_DIRECTORY ${_golden_bin})

# A sweep killed with -9 mid-run resumes without losing or repeating a point.
add_test(NAME golden_sweep_resume COMMAND bash ${_golden_src}/sweep_resume.sh $<TARGET_FILE:grugsim>
  ${PROJECT_SOURCE_DIR} ${_golden_bin}/work/sweep_resume)
set_tests_properties(golden_sweep_resume PROPERTIES LABELS "golden" TIMEOUT 300 WORKING_DIRECTORY ${_golden_bin})

# The Slurm backend of `grugsim sweep` on a single-node cluster the test starts itself
# (installs Slurm with apt-get when missing; skipped, 77, when it cannot). Label slow:
# not part of `ctest --preset release`; run it with `ctest --preset slow`.
add_test(NAME golden_slurm_sweep COMMAND bash ${_golden_src}/slurm_sweep.sh $<TARGET_FILE:grugsim>
  ${PROJECT_SOURCE_DIR} ${_golden_bin}/work/slurm_sweep)
set_tests_properties(golden_slurm_sweep PROPERTIES
  LABELS "slow;golden" SKIP_RETURN_CODE 77 TIMEOUT 1800 RUN_SERIAL TRUE WORKING_DIRECTORY ${_golden_bin})

# Determinism across -j: a timed (lt and at) sweep gives byte-identical results.csv and
# stats.json at -j 1 and -j 3.
add_test(NAME golden_sweep_determinism COMMAND bash ${_golden_src}/sweep_determinism.sh $<TARGET_FILE:grugsim>
  ${PROJECT_SOURCE_DIR} ${_golden_bin}/work/sweep_determinism)
set_tests_properties(golden_sweep_determinism PROPERTIES LABELS "golden" TIMEOUT 300 WORKING_DIRECTORY ${_golden_bin})

# grug_golden_script(<test> <script.sh> <work subfolder> <labels> <timeout>): a shell
# test that takes the grugsim binary and its own work folder.
function(grug_golden_script name script work labels timeout)
  add_test(NAME ${name} COMMAND bash ${_golden_src}/${script} $<TARGET_FILE:grugsim> ${_golden_bin}/work/${work})
  set_tests_properties(${name} PROPERTIES LABELS "${labels}" TIMEOUT ${timeout} WORKING_DIRECTORY ${_golden_bin})
endfunction()

# The fidelity ladder end to end: identical functional figures on every rung, and LT at
# q = 10 and 100 ns within 6 % of the AT reference's cycles (docs/LADDER.md).
grug_golden_script(golden_ladder ladder_accuracy.sh ladder "golden;integration" 300)

# The hash table in DRAM: a lookup's wait is its whole round trip, the same in AT and LT
# on an unloaded machine.
grug_golden_script(golden_table_in_dram table_in_dram.sh table_in_dram "golden;integration" 300)

# Energy: functional on-chip energy = AT's = LT's on the same rays (the counts are shared);
# functional DRAM read-burst energy = AT's read energy; the fixed model's bytes x pJ/byte.
grug_golden_script(golden_energy energy.sh energy "golden;integration" 300)

# Caches (modern.toml's L1 and L2, a table cache): hits equal functional in AT and LT,
# reads unchanged, fewer DRAM requests, stats per level; bad cache keys exit 2.
grug_golden_script(golden_caches caches.sh caches "golden;integration" 300)

# The memory-image cache through the binary: mapped = built stats, list/prune, LRU under
# the cap, damaged and old-format files rebuilt, bad settings exit 2, thread count inert.
grug_golden_script(golden_image_cache image_cache.sh image_cache "golden;integration" 300)

# stats.max_windows bounds the per-window series: a tiny stats.window_ns stops with exit 2.
grug_golden_script(golden_stats_windows stats_windows.sh stats_windows "golden" 120)

# Output paths checked before any work (writable, not an input, not another output);
# no stale results in a reused --out.
grug_golden_script(golden_output_paths output_paths.sh output_paths "golden" 120)

# Ray rates with fitting units; timing.json gives each scheme of a timed --scheme both run its
# own wall time, and says when a trace made the schemes share one kernel.
grug_golden_script(golden_report_units report_units.sh report_units "golden" 120)

# Memory bounds: a functional run streams its rays (bytes per input ray, with and
# without effects); a frame or a timed run's rays over run.max_memory_mb exit 2 at once.
grug_golden_script(golden_memory_bounds memory_bounds.sh memory_bounds "golden" 300)

# Ten million input rays on cornell_box.glb under 1 GB (issue 15). Label slow.
add_test(NAME golden_memory_10m COMMAND bash ${_golden_src}/memory_10m.sh $<TARGET_FILE:grugsim> ${GRUG_SCENES_DIR}
  ${_golden_bin}/work/memory_10m)
set_tests_properties(golden_memory_10m PROPERTIES
  LABELS "slow;golden;scenes" SKIP_RETURN_CODE 77 TIMEOUT 1800 RUN_SERIAL TRUE WORKING_DIRECTORY ${_golden_bin})

# trace.vcd_max_mb stops the VCD at its bound with a warning; the results are complete.
grug_golden_script(golden_trace_bounds trace_bounds.sh trace_bounds "golden" 300)


# trace.dram written by AT and LT runs, replayed by `grugsim dram replay` within 1 %
# of the run's DRAM latencies; bad traces exit 2; an import warns once.
grug_golden_script(golden_dram_trace dram_trace.sh dram_trace "golden;integration" 300)

# Error messages name what the user wrote: the flag, a duplicate flag, a bad eye/look_at,
# a leaf where a table is, a cache folder that is a file, a failed ladder rung.
grug_golden_script(golden_cli_messages cli_messages.sh cli_messages "golden" 300)

# A run is not silent in a batch log: progress lines, invalid input rays by reason, a
# scene without triangles or outside the supported coordinate range (and none at its ends).
grug_golden_script(golden_run_warnings run_warnings.sh run_warnings "golden" 300)

# What a sweep tells a batch log: its ETA, why a point failed; no-point constraints exit 2;
# float ranges in the decimals meant.
add_test(NAME golden_sweep_messages COMMAND bash ${_golden_src}/sweep_messages.sh $<TARGET_FILE:grugsim>
  ${PROJECT_SOURCE_DIR} ${_golden_bin}/work/sweep_messages)
set_tests_properties(golden_sweep_messages PROPERTIES LABELS "golden" TIMEOUT 300 WORKING_DIRECTORY ${_golden_bin})

# The paper's direction (GrUG needs more reads than kd on a tiny box, fewer on a large
# scene) and every traversal read count of both schemes, pinned exactly.
grug_golden_script(golden_paper_direction paper_direction.sh paper_direction "golden" 300)

# Every key of the timed machine reaches its module (a run with it changed moves the
# timed figures, energy or area), and every such key in configs/README.md has a case.
grug_golden_script(golden_keys_reach keys_reach.sh keys_reach "golden;integration" 300)

# grug_unit.dda = "group": the same hits, reads and steps as the cell mode; the DDA's
# busy time per group as the closed form says, in AT and LT.
grug_golden_script(golden_dda_modes dda_modes.sh dda_modes "golden;integration" 300)
