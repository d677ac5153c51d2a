# Hard numerical cases (label "hard"): every tests/hard/*.cpp is its own executable,
# hard_<name>. Files ending in _timed.cpp elaborate the SystemC platform, so they use
# grug_sc_test (sc_main from support/, one process per TEST); the others are plain gtest.
# HardSupport.h (same folder) holds the shared checks, scenes and ray families.
file(GLOB _hard_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(f ${_hard_files})
  if(f MATCHES "_timed\\.cpp$")
    grug_sc_test(hard ${f})
  else()
    grug_gtest(hard ${f} LIBS grug::workloads grug::core_kernel grug::grug_kernel grug_platform)
  endif()
endforeach()
