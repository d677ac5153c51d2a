# Pure behaviour of the DRAM: configuration and presets, the address decoder, bank
# state and timing checker, the banked channel scheduler, the fixed-latency pipe and
# the loosely-timed reservation model. No SystemC.
file(GLOB GRUG_DRAM_KERNEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/kernel/*.cpp)
add_library(grug_dram_kernel STATIC ${GRUG_DRAM_KERNEL_SOURCES})
add_library(grug::dram_kernel ALIAS grug_dram_kernel)
target_include_directories(grug_dram_kernel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/kernel)
target_link_libraries(grug_dram_kernel PUBLIC grug::workloads PRIVATE grug_warnings)

# tests/unit links every test with the same LIBS; the DRAM test also needs this
# target. The test target is created later (tests/ follows modules/), so link it
# once the top directory has been read. Remove this when tests/unit names
# grug::dram_kernel itself.
function(grug_dram_link_unit_test)
  if(TARGET unit_dram_model)
    target_link_libraries(unit_dram_model PRIVATE grug::dram_kernel)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL grug_dram_link_unit_test)
