# One executable per file. LIBS name what each test links beyond workloads.
file(GLOB _files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(f ${_files})
  grug_gtest(unit ${f} LIBS grug::workloads grug::core_kernel grug::dram_kernel grug::core_engine grug::cache_kernel
            grug::interconnect_kernel grug::tablemem_kernel grug_platform)
endforeach()
