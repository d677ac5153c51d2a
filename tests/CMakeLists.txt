# Test labels: unit (no SystemC kernel), integration (SystemC, one process per
# test), golden (whole program on tiny scenes), hard (numerical cases), slow
# (excluded from the default run), scenes (needs the shared benchmark scenes).
# Every tests/<label>/<name>.cpp is its own executable, <label>_<name>.
set(GRUG_SCENES_DIR "${PROJECT_SOURCE_DIR}/../shared/scenes" CACHE PATH "Shared benchmark scenes (.glb)")

add_library(grug_testsupport STATIC support/TestSupport.cpp support/RayGenerators.cpp support/SceneFixtures.cpp support/Oracle.cpp)
target_include_directories(grug_testsupport PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(grug_testsupport PRIVATE GRUG_SOURCE_TREE="${PROJECT_SOURCE_DIR}")
target_link_libraries(grug_testsupport PUBLIC GTest::gtest grug::workloads grug::core_kernel grug_platform)
target_compile_definitions(grug_testsupport PRIVATE GRUG_SCENES_DIR="${GRUG_SCENES_DIR}")

# One target per label that builds every test executable of it (`tests_unit`,
# `tests_hard`, ...), so a build can make just what `ctest -L <label>` runs (.ci/run
# does for its sanitizer pass).
foreach(_label unit integration hard)
  add_custom_target(tests_${_label})
endforeach()

# grug_gtest(<label> <file.cpp> LIBS <targets...>)
function(grug_gtest label file)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  get_filename_component(stem ${file} NAME_WE)
  set(name ${label}_${stem})
  add_executable(${name} ${file})
  target_link_libraries(${name} PRIVATE grug_testsupport GTest::gtest_main grug_warnings ${ARG_LIBS})
  add_dependencies(tests_${label} ${name})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/modules/common)
  gtest_discover_tests(${name} PROPERTIES LABELS "${label}" DISCOVERY_TIMEOUT 60
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endfunction()

# SystemC tests: one process per test (gtest_discover_tests), sc_main from support/.
function(grug_sc_test label file)
  get_filename_component(stem ${file} NAME_WE)
  set(name ${label}_${stem})
  add_executable(${name} ${file} ${PROJECT_SOURCE_DIR}/tests/support/ScMain.cpp)
  target_link_libraries(${name} PRIVATE grug_testsupport grug_platform_timed GTest::gtest grug_warnings)
  add_dependencies(tests_${label} ${name})
  gtest_discover_tests(${name} PROPERTIES LABELS "${label}" DISCOVERY_TIMEOUT 60 TIMEOUT 300
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endfunction()

add_subdirectory(unit)
file(GLOB GRUG_INTEGRATION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/integration/*.cpp)
foreach(f ${GRUG_INTEGRATION_TESTS})
  grug_sc_test(integration ${f})
endforeach()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/hard/CMakeLists.txt)
  add_subdirectory(hard)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/golden/CMakeLists.txt)
  add_subdirectory(golden)
endif()
