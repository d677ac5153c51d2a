# Pure behaviour of the processor core: ray/triangle intersection and the
# kd-tree traversal step machine. No SystemC.
file(GLOB GRUG_CORE_KERNEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/kernel/*.cpp)
add_library(grug_core_kernel STATIC ${GRUG_CORE_KERNEL_SOURCES})
add_library(grug::core_kernel ALIAS grug_core_kernel)
target_include_directories(grug_core_kernel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/kernel)
target_link_libraries(grug_core_kernel PUBLIC grug::workloads PRIVATE grug_warnings)

# The core's timing as data (also the GrUG unit's hash, DDA and done-buffer timing).
add_library(grug_core_engine STATIC engine/CoreEngine.cpp)
add_library(grug::core_engine ALIAS grug_core_engine)
target_include_directories(grug_core_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/engine
                                                 ${CMAKE_CURRENT_SOURCE_DIR}/../common) # Calendar.h (no SystemC)
target_link_libraries(grug_core_engine PUBLIC grug::core_kernel grug::grug_kernel PRIVATE grug_warnings) # GrugUnitConfig.h
