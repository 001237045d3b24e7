cmake_minimum_required(VERSION 3.25)
project(tessera VERSION 0.1.0 DESCRIPTION "Networked ray-tracing render service" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TESSERA_BUILD_TESTS "Build the GoogleTest suite" ON)

option(TESSERA_BUILD_BENCH "Build the benchmarks" ON)
# The presets `asan` and `tsan` set it; scripts/test.sh runs the suite under both.
set(TESSERA_SANITIZER "" CACHE STRING
    "Sanitizers to build with: address (AddressSanitizer and UndefinedBehaviorSanitizer), thread (ThreadSanitizer), or none")
set_property(CACHE TESSERA_SANITIZER PROPERTY STRINGS "" address thread)
option(TESSERA_FUZZ "Build the fuzz targets as libFuzzer programs (clang only; preset fuzz)" OFF)
# Profile-guided optimisation of the renderer (GCC): scripts/build-release.sh builds it with
# `generate` (preset pgo-train), renders the example scenes with it, and builds the release
# preset with `use` and that profile.
set(TESSERA_PGO "" CACHE STRING
    "Profile-guided optimisation of the renderer: generate (instrument it), use (optimise it with the profile in TESSERA_PGO_DIR), or none")
set_property(CACHE TESSERA_PGO PROPERTY STRINGS "" generate use)
set(TESSERA_PGO_DIR "${CMAKE_SOURCE_DIR}/build/pgo-profile" CACHE PATH
    "Where TESSERA_PGO=generate writes the profile and TESSERA_PGO=use reads it")

# Warnings, gathered in one target that every target links PRIVATE.
add_library(tessera_warnings INTERFACE)
target_compile_options(tessera_warnings INTERFACE
    -Wall -Wextra -Wpedantic
    -Wshadow              # a local that hides a member or an outer local
    -Wnon-virtual-dtor    # a class with virtuals that is deleted through a base pointer
    -Wimplicit-fallthrough
    # Every field of the scene model has a default; leaving the trailing ones out of an
    # aggregate initialiser is how the model is meant to be used.
    -Wno-missing-field-initializers)

# Floating point must give the same bits on every build and machine: no contraction of a*b+c
# into an FMA (which some CPUs have and others lack), no fast-math reassociation.
add_library(tessera_fp INTERFACE)
target_compile_options(tessera_fp INTERFACE -ffp-contract=off -fno-fast-math)

# A report fails the test that caused it: no recovery, and the error exit code of each
# sanitizer's runtime (its options come from the environment, see CMakePresets.json).
if(TESSERA_SANITIZER STREQUAL "address")
    # float-cast-overflow (a double out of an int's range, or NaN, converted to int) is part of
    # clang's "undefined" but not of GCC's: named, so that the g++ build catches it too.
    add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all
                        -fno-omit-frame-pointer)
    add_link_options(-fsanitize=address,undefined,float-cast-overflow)
elseif(TESSERA_SANITIZER STREQUAL "thread")
    add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
    add_link_options(-fsanitize=thread)
elseif(NOT TESSERA_SANITIZER STREQUAL "")
    message(FATAL_ERROR "TESSERA_SANITIZER: ${TESSERA_SANITIZER} is not address, thread or empty")
endif()
if(TESSERA_FUZZ)
    if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
        message(FATAL_ERROR "TESSERA_FUZZ needs clang (libFuzzer): cmake --preset fuzz")
    endif()
    # Everything the targets reach is instrumented for coverage, so that libFuzzer sees the
    # parsers' branches; only the fuzz programs link libFuzzer's main (fuzz/CMakeLists.txt).
    add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                        -fno-omit-frame-pointer)
    add_link_options(-fsanitize=address,undefined)
endif()

find_package(nlohmann_json 3.10 REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(ZLIB REQUIRED)
find_path(STB_INCLUDE_DIR stb/stb_image.h REQUIRED)
# Debian's cpp-httplib is a compiled library; its pkg-config flags (OpenSSL, zlib, brotli
# support) change its types' layout, so every user of it must compile with them.
pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

add_subdirectory(renderer)
add_subdirectory(client)
add_subdirectory(server)

# `cmake --install`: the two programs, and beside them (../share/tessera/, where the server
# looks when no --examples-dir or --charts-dir is given) the example scenes and the charts.
include(GNUInstallDirs)
install(TARGETS tessera tessera-server RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY scenes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/tessera/scenes
        FILES_MATCHING PATTERN "*.json")
install(DIRECTORY docs/charts/ DESTINATION ${CMAKE_INSTALL_DATADIR}/tessera/charts OPTIONAL
        FILES_MATCHING PATTERN "*.json")

if(TESSERA_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
if(TESSERA_BUILD_BENCH)
    add_subdirectory(bench)
endif()
add_subdirectory(fuzz)
