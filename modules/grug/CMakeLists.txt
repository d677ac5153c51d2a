# Pure behaviour of the GrUG unit: fixed-point setup, hash, integer DDA and the
# GrUG traversal step machine. No SystemC.
file(GLOB GRUG_GRUG_KERNEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/kernel/*.cpp)
add_library(grug_grug_kernel STATIC ${GRUG_GRUG_KERNEL_SOURCES})
add_library(grug::grug_kernel ALIAS grug_grug_kernel)
target_include_directories(grug_grug_kernel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/kernel
                                                 ${CMAKE_CURRENT_SOURCE_DIR}/../common) # ConfigSchema.h (no SystemC)
target_link_libraries(grug_grug_kernel PUBLIC grug::core_kernel grug::workloads PRIVATE grug_warnings)
