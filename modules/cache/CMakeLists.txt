# Pure behaviour of a cache: set-associative tags with LRU, a hit latency and a
# file of MSHRs (outstanding misses; merges and stalls), for AT (calls in time
# order) and LT (bookings in any order). No SystemC.
file(GLOB GRUG_CACHE_KERNEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/kernel/*.cpp)
add_library(grug_cache_kernel STATIC ${GRUG_CACHE_KERNEL_SOURCES})
add_library(grug::cache_kernel ALIAS grug_cache_kernel)
target_include_directories(grug_cache_kernel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/kernel)
target_link_libraries(grug_cache_kernel PUBLIC grug::workloads PRIVATE grug_warnings)
