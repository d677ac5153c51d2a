# Pure behaviour of the table memory: clock edges, bank mapping, port limit and
# latency of the on-chip table, for AT (busy-until, calls in arrival order) and LT
# (calendar bookings in any order), and the waits of lookups in DRAM. No SystemC.
add_library(grug_tablemem_kernel STATIC kernel/TableKernel.cpp)
add_library(grug::tablemem_kernel ALIAS grug_tablemem_kernel)
target_include_directories(grug_tablemem_kernel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/kernel
                                                      ${CMAKE_CURRENT_SOURCE_DIR}/../common) # Calendar.h, WaitStats.h (no SystemC)
target_link_libraries(grug_tablemem_kernel PUBLIC grug::workloads nlohmann_json::nlohmann_json PRIVATE grug_warnings)
