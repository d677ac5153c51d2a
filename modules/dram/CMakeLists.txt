# Pure behaviour of the DRAM: configuration and presets, the address decoder, bank
# state and timing checker, the banked channel scheduler, the fixed-latency pipe and
# the loosely-timed reservation model. No SystemC.
file(GLOB GRUG_DRAM_KERNEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/kernel/*.cpp)
add_library(grug_dram_kernel STATIC ${GRUG_DRAM_KERNEL_SOURCES})
add_library(grug::dram_kernel ALIAS grug_dram_kernel)
target_include_directories(grug_dram_kernel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/kernel
                                                  ${CMAKE_CURRENT_SOURCE_DIR}/../common) # Calendar.h (no SystemC)
target_link_libraries(grug_dram_kernel PUBLIC grug::workloads PRIVATE grug_warnings)
