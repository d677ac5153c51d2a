# Pure behaviour of the GrUG unit: fixed-point setup, hash, integer DDA and the
# GrUG traversal step machine. No SystemC.
file(GLOB GRUG_GRUG_KERNEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/kernel/*.cpp)
if(GRUG_GRUG_KERNEL_SOURCES)
  add_library(grug_grug_kernel STATIC ${GRUG_GRUG_KERNEL_SOURCES})
else()
  add_library(grug_grug_kernel INTERFACE)
endif()
add_library(grug::grug_kernel ALIAS grug_grug_kernel)
