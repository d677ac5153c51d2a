# Hard numerical cases (label "hard"): every tests/hard/*.cpp is its own executable,
# hard_<name>. Files ending in _timed.cpp elaborate the SystemC platform (sc_main from
# tests/support, one process per TEST); the others are plain gtest.
# HardSupport.h (checks, driver, structure views) and HardCases.h (scenes, ray families)
# are shared headers in this folder.

# grug_sc_test() of tests/CMakeLists.txt names ScMain.cpp relative to
# CMAKE_CURRENT_SOURCE_DIR, which is this folder when it is called from here; so this
# is the same function with the path taken from the project root.
function(hard_sc_test label file)
  get_filename_component(stem ${file} NAME_WE)
  set(name ${label}_${stem})
  add_executable(${name} ${file} ${PROJECT_SOURCE_DIR}/tests/support/ScMain.cpp)
  target_link_libraries(${name} PRIVATE grug_testsupport grug_platform_timed GTest::gtest grug_warnings)
  add_dependencies(tests_${label} ${name})
  gtest_discover_tests(${name} PROPERTIES LABELS "${label}" DISCOVERY_TIMEOUT 60 TIMEOUT 300
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endfunction()

file(GLOB _hard_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(f ${_hard_files})
  if(f MATCHES "_timed\\.cpp$")
    hard_sc_test(hard ${f})
  else()
    grug_gtest(hard ${f} LIBS grug::workloads grug::core_kernel grug::grug_kernel grug_platform)
    # The whole file again with every case on each compact table (GRUG_HARD_TABLE,
    # HardSupport.h): one ctest entry per file, hard_table_brick_<name>, hard_table_brick_kd_<name>.
    get_filename_component(_stem ${f} NAME_WE)
    foreach(_table brick brick_kd)
      add_test(NAME hard_table_${_table}_${_stem} COMMAND hard_${_stem} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
      set_tests_properties(hard_table_${_table}_${_stem} PROPERTIES LABELS hard ENVIRONMENT GRUG_HARD_TABLE=${_table} TIMEOUT 900)
    endforeach()
  endif()
endforeach()
