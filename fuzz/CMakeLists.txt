# libFuzzer targets for grugsim. A standalone project, deliberately NOT part of the
# top-level build: it needs clang (libFuzzer ships with clang, not gcc) and compiles
# the repository's sources again with sanitizers. See fuzz/README.md.
#
#   cmake -S fuzz -B build/fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++
#   ninja -j1 -C build/fuzz
cmake_minimum_required(VERSION 3.25)
project(grugsim_fuzz LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (-DCMAKE_CXX_COMPILER=clang++)")
endif()

get_filename_component(GRUG_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/.. ABSOLUTE)

find_package(glm REQUIRED)
find_package(nlohmann_json REQUIRED)

# Every object is instrumented for coverage and checked by ASan and UBSan; UBSan
# findings abort (no recovery), so the fuzzer stops on them like on a crash.
set(_san -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
add_compile_options(${_san} -fsanitize=fuzzer-no-link -O1 -g)
add_link_options(${_san})

# The sources under test, compiled again here with the flags above.
file(GLOB _geometry CONFIGURE_DEPENDS ${GRUG_ROOT}/workloads/geometry/*.cpp)
file(GLOB _build CONFIGURE_DEPENDS ${GRUG_ROOT}/workloads/accel/*.cpp)
file(GLOB _image CONFIGURE_DEPENDS ${GRUG_ROOT}/workloads/image/*.cpp)
file(GLOB _rays CONFIGURE_DEPENDS ${GRUG_ROOT}/workloads/rays/*.cpp)
file(GLOB _core CONFIGURE_DEPENDS ${GRUG_ROOT}/modules/core/kernel/*.cpp)
file(GLOB _grug CONFIGURE_DEPENDS ${GRUG_ROOT}/modules/grug/kernel/*.cpp)

add_library(fuzz_grug STATIC ${_geometry} ${_build} ${_image} ${_rays} ${_core} ${_grug}
            ${GRUG_ROOT}/platform/src/run/FunctionalRun.cpp)
target_include_directories(fuzz_grug PUBLIC ${GRUG_ROOT}/workloads ${GRUG_ROOT}/modules/core/kernel
                           ${GRUG_ROOT}/modules/grug/kernel ${GRUG_ROOT}/platform/src/run)
target_link_libraries(fuzz_grug PUBLIC glm::glm nlohmann_json::nlohmann_json)

# The glTF loader with tinygltf compiled from its header in this project, so that the
# parser is instrumented too (Debian's libtinygltf.so is not). The loader installs its
# own image callback, so stb_image is left out without changing what is parsed.
add_library(fuzz_gltf_loader STATIC ${GRUG_ROOT}/workloads/scene/GltfLoader.cpp
            ${CMAKE_CURRENT_SOURCE_DIR}/tinygltf_impl.cpp)
target_include_directories(fuzz_gltf_loader PUBLIC ${GRUG_ROOT}/workloads)
target_compile_definitions(fuzz_gltf_loader PRIVATE TINYGLTF_NO_STB_IMAGE TINYGLTF_NO_STB_IMAGE_WRITE)
target_link_libraries(fuzz_gltf_loader PUBLIC fuzz_grug)

# The config and sweep-spec path: Config, Params (with the DRAM table and dram.import's
# DRAMsim3 reader), SweepSpec. toml++ is used header-only here (Debian's CMake package
# would link its uninstrumented shared library), so the TOML parser is instrumented too.
set(_dram ${GRUG_ROOT}/modules/dram/kernel/Dramsim3Ini.cpp ${GRUG_ROOT}/modules/dram/kernel/DramConfig.cpp
    ${GRUG_ROOT}/modules/dram/kernel/AddressDecoder.cpp)
add_library(fuzz_config_lib STATIC ${GRUG_ROOT}/platform/src/config/Config.cpp ${GRUG_ROOT}/platform/src/config/ConfigOutput.cpp
            ${GRUG_ROOT}/platform/src/config/Params.cpp ${GRUG_ROOT}/platform/src/config/ParamsDram.cpp
            ${GRUG_ROOT}/platform/src/commands/sweep/SweepSpec.cpp ${GRUG_ROOT}/platform/src/config/TomlText.cpp ${_dram})
target_include_directories(fuzz_config_lib PUBLIC ${GRUG_ROOT}/modules/dram/kernel ${GRUG_ROOT}/platform/src/config
                           ${GRUG_ROOT}/modules/interconnect/kernel ${GRUG_ROOT}/modules/tablemem/kernel ${GRUG_ROOT}/modules/common
                           ${GRUG_ROOT}/modules/core/engine ${GRUG_ROOT}/modules/grug/kernel
                           ${GRUG_ROOT}/platform/src/commands/sweep)
target_compile_definitions(fuzz_config_lib PUBLIC TOML_HEADER_ONLY=1)
target_link_libraries(fuzz_config_lib PUBLIC fuzz_grug)

foreach(t fuzz_gltf fuzz_rays_hits fuzz_config)
  add_executable(${t} ${t}.cpp)
  target_compile_options(${t} PRIVATE -fsanitize=fuzzer)
  target_link_options(${t} PRIVATE -fsanitize=fuzzer)
  target_compile_options(${t} PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
endforeach()
target_link_libraries(fuzz_gltf PRIVATE fuzz_gltf_loader)
target_link_libraries(fuzz_rays_hits PRIVATE fuzz_grug)
target_link_libraries(fuzz_config PRIVATE fuzz_config_lib)
target_compile_definitions(fuzz_config PRIVATE GRUG_ROOT="${GRUG_ROOT}")
