# Golden tests: the whole program on fixed inputs, checked against committed
# brute-force results (golden_tiny) and against Intel Embree on the shared scenes
# (golden_embree_*).
#
# They need gen_rays and embree_check, which are bench/ targets, and bench/ is added
# after tests/ in the top-level CMakeLists.txt. So the tests are declared by
# crosscheck.cmake, run at the end of the top-level directory (a deferred call), when
# every target is known and `if(TARGET ...)` gives the right answer. The tests then
# belong to the top-level directory: run them with `ctest --test-dir <build> -L golden`.
# crosscheck.cmake has an include guard, so including it from bench/CMakeLists.txt as
# well is harmless.
cmake_language(EVAL CODE
  "cmake_language(DEFER DIRECTORY [[${PROJECT_SOURCE_DIR}]] CALL include [[${CMAKE_CURRENT_LIST_DIR}/crosscheck.cmake]])")
