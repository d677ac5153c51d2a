# modules: hardware blocks. Each block's pure behaviour is a SystemC-free target
# (kernel/, engine/); the SystemC wrappers of all blocks form grug_modules.
add_subdirectory(core)
add_subdirectory(grug)
add_subdirectory(cache)
add_subdirectory(interconnect)
add_subdirectory(tablemem)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/dram/CMakeLists.txt)
  add_subdirectory(dram)
endif()

set(_blocks core grug interconnect tablemem dram cache)
set(GRUG_SC_SOURCES)
set(GRUG_SC_INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/common)
foreach(b ${_blocks})
  file(GLOB _s CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${b}/*.cpp)
  list(APPEND GRUG_SC_SOURCES ${_s})
  list(APPEND GRUG_SC_INCLUDES ${CMAKE_CURRENT_SOURCE_DIR}/${b})
endforeach()
add_library(grug_modules STATIC ${GRUG_SC_SOURCES})
add_library(grug::modules ALIAS grug_modules)
target_include_directories(grug_modules PUBLIC ${GRUG_SC_INCLUDES})
target_link_libraries(grug_modules
  PUBLIC PkgConfig::SystemC grug::core_engine grug::grug_kernel grug::cache_kernel grug::interconnect_kernel
         grug::tablemem_kernel nlohmann_json::nlohmann_json
  PRIVATE grug_warnings)
if(TARGET grug_dram_kernel)
  target_link_libraries(grug_modules PUBLIC grug_dram_kernel)
endif()
