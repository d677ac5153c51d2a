# platform: putting a machine together and running it. Rooms (docs/ARCHITECTURE.md):
#   src/config    the schema (Params), config files and --set (Config), TOML screening
#   src/run       what a run needs besides simulation: the scene source, input checks,
#                 the memory estimate, the functional driver
#   src/report    stats.json, timing.json, EXR/PNG, shading, energy and area, traces'
#                 writers (Chrome, VCD bound), progress, atomic files
#   src/commands  one file per grugsim command (run, ladder, cache, dram replay, scene
#                 info); src/commands/sweep: the sweep spec, its local and Slurm backends
#                 and results.csv (points are processes)
#   src/sim       the timed machine (SystemC): elaboration, the timed run, each scheme
#                 alone in a child process
set(GRUG_PLATFORM_DIRS config run report commands commands/sweep)
set(GRUG_PLATFORM_SOURCES)
set(GRUG_PLATFORM_INCLUDES)
foreach(dir ${GRUG_PLATFORM_DIRS})
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${dir}/*.cpp)
  list(APPEND GRUG_PLATFORM_SOURCES ${_src})
  list(APPEND GRUG_PLATFORM_INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/src/${dir})
endforeach()
# `grugsim run` drives the timed machine: it is built with the SystemC part.
set(GRUG_RUN_COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/src/commands/RunCommand.cpp)
list(REMOVE_ITEM GRUG_PLATFORM_SOURCES ${GRUG_RUN_COMMAND})
add_library(grug_platform STATIC ${GRUG_PLATFORM_SOURCES})
add_library(grug::platform ALIAS grug_platform)
target_include_directories(grug_platform PUBLIC ${GRUG_PLATFORM_INCLUDES})
target_link_libraries(grug_platform
  PUBLIC grug::workloads grug::core_kernel grug::core_engine grug::grug_kernel grug::dram_kernel
         grug::cache_kernel grug::interconnect_kernel grug::tablemem_kernel nlohmann_json::nlohmann_json
  PRIVATE OpenEXR::OpenEXR PNG::PNG CLI11::CLI11 tomlplusplus::tomlplusplus grug_warnings)
target_compile_definitions(grug_platform PRIVATE GRUGSIM_VERSION="${PROJECT_VERSION}"
  GRUG_SOURCE_DIR="${PROJECT_SOURCE_DIR}") # the ladder's plot script

# Simulation (SystemC): elaboration of the machine, the timed run, the run command.
file(GLOB GRUG_TIMED_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/sim/*.cpp)
add_library(grug_platform_timed STATIC ${GRUG_TIMED_SOURCES} ${GRUG_RUN_COMMAND})
add_library(grug::platform_timed ALIAS grug_platform_timed)
target_include_directories(grug_platform_timed PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src/sim)
target_link_libraries(grug_platform_timed PUBLIC grug_platform grug::modules PRIVATE grug_warnings)
target_compile_definitions(grug_platform_timed PRIVATE GRUGSIM_VERSION="${PROJECT_VERSION}")

add_executable(grugsim src/main.cpp)
target_link_libraries(grugsim PRIVATE grug_platform grug_platform_timed CLI11::CLI11 grug_warnings)
target_compile_definitions(grugsim PRIVATE GRUGSIM_VERSION="${PROJECT_VERSION}")
