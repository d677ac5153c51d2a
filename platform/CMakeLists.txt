# platform: putting a machine together and running it: config, the grugsim
# command, stats, reports and image outputs.
# src/sweep: `grugsim sweep` (spec, backends, results.csv); it runs points as processes
# and holds no SystemC.
file(GLOB GRUG_PLATFORM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/src/sweep/*.cpp)
list(FILTER GRUG_PLATFORM_SOURCES EXCLUDE REGEX ".*/main\\.cpp$")
if(GRUG_PLATFORM_SOURCES)
  add_library(grug_platform STATIC ${GRUG_PLATFORM_SOURCES})
  add_library(grug::platform ALIAS grug_platform)
  target_include_directories(grug_platform PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}/src/sweep)
  target_link_libraries(grug_platform
    PUBLIC grug::workloads grug::core_kernel grug::grug_kernel grug::dram_kernel nlohmann_json::nlohmann_json
    PRIVATE OpenEXR::OpenEXR PNG::PNG CLI11::CLI11 tomlplusplus::tomlplusplus grug_warnings)
  target_compile_definitions(grug_platform PRIVATE GRUGSIM_VERSION="${PROJECT_VERSION}")
endif()
# Simulation (SystemC): elaboration of the machine, the timed run, the run command.
file(GLOB GRUG_TIMED_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/sim/*.cpp)
add_library(grug_platform_timed STATIC ${GRUG_TIMED_SOURCES})
add_library(grug::platform_timed ALIAS grug_platform_timed)
target_include_directories(grug_platform_timed PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src/sim)
target_link_libraries(grug_platform_timed PUBLIC grug_platform grug::modules PRIVATE grug_warnings)
target_compile_definitions(grug_platform_timed PRIVATE GRUGSIM_VERSION="${PROJECT_VERSION}"
  GRUG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp)
  add_executable(grugsim src/main.cpp)
  target_link_libraries(grugsim PRIVATE grug_platform grug_platform_timed CLI11::CLI11 grug_warnings)
  target_compile_definitions(grugsim PRIVATE GRUGSIM_VERSION="${PROJECT_VERSION}")
endif()
