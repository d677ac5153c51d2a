# Pure behaviour of the interconnect: request arbitration (round robin or fixed
# priority, one grant per cycle), latency each way and the FIFO response channel,
# for AT (queues, calls in time order) and LT (calendar bookings in any order). No SystemC.
add_library(grug_interconnect_kernel STATIC kernel/InterconnectKernel.cpp)
add_library(grug::interconnect_kernel ALIAS grug_interconnect_kernel)
target_include_directories(grug_interconnect_kernel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/kernel
                                                          ${CMAKE_CURRENT_SOURCE_DIR}/../common) # Calendar.h, WaitStats.h (no SystemC)
target_link_libraries(grug_interconnect_kernel PUBLIC nlohmann_json::nlohmann_json PRIVATE grug_warnings)
