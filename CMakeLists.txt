# xylo: volumetric baking of procedural solid wood (Kawai 2000 and beyond).
cmake_minimum_required(VERSION 3.20)
project(xylo VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(XYLO_BUILD_TESTS "Build the test suite" ON)
option(XYLO_BUILD_BENCH "Build the benchmarks" ON)
# libFuzzer targets in tests/fuzz (clang; scripts/fuzz.sh): every library instrumented for the
# fuzzer and built with ASan and UBSan.
option(XYLO_FUZZ "Build the libFuzzer targets (clang)" OFF)
# Sanitizer builds (scripts/sanitize.sh): "address,undefined" (ASan + UBSan, g++ or clang) or
# "thread" (TSan). Every report stops the program (no recovery), so a test that provokes one fails.
# jemalloc stays out of them (the sanitizers bring their own allocator), and the .vdb reader child
# has its time limit but no address-space limit (ASan and TSan reserve terabytes of shadow memory).
set(XYLO_SANITIZE "" CACHE STRING "Sanitizers for the whole build: address,undefined or thread")
if(XYLO_FUZZ AND XYLO_SANITIZE STREQUAL "")
  set(XYLO_SANITIZE "address,undefined" CACHE STRING "" FORCE)
endif()
if(XYLO_FUZZ AND NOT XYLO_SANITIZE STREQUAL "address,undefined")
  message(FATAL_ERROR "XYLO_FUZZ goes with XYLO_SANITIZE=address,undefined, not '${XYLO_SANITIZE}'")
endif()
if(NOT XYLO_SANITIZE STREQUAL "")
  if(NOT XYLO_SANITIZE MATCHES "^(address,undefined|thread)$")
    message(FATAL_ERROR "XYLO_SANITIZE: 'address,undefined' or 'thread', not '${XYLO_SANITIZE}'")
  endif()
  # Line tables are all a sanitizer's report needs, at a fraction of full debug information's
  # compile time (-g doubles it for OpenVDB's templates).
  add_compile_options(-fsanitize=${XYLO_SANITIZE} -fno-omit-frame-pointer
                      $<IF:$<CXX_COMPILER_ID:Clang>,-gline-tables-only,-g1>)
  if(XYLO_SANITIZE STREQUAL "address,undefined")
    add_compile_options(-fno-sanitize-recover=undefined)
    if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")  # TBB's idioms that UBSan reports (see the file)
      add_compile_options(-fsanitize-ignorelist=${PROJECT_SOURCE_DIR}/cmake/ubsan-ignorelist.txt)
    endif()
  endif()
  add_link_options(-fsanitize=${XYLO_SANITIZE})
  add_compile_definitions(XYLO_SANITIZED=1)
endif()
if(XYLO_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "XYLO_FUZZ needs clang (CXX=clang++): libFuzzer is clang's")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# Link-time optimisation: the field's inner loop calls into the model's parts (rings, grain,
# cells, vessels, rays) for every voxel, and seen whole the program inlines and specialises
# them (about 6 % fewer instructions per voxel; the same numbers, as nothing is contracted,
# see -ffp-contract=off below). It costs about a minute of linking on two cores.
option(XYLO_LTO "Link-time optimisation in Release builds" ON)
if(XYLO_LTO AND CMAKE_BUILD_TYPE STREQUAL "Release")
  include(CheckIPOSupported)
  check_ipo_supported(RESULT XYLO_IPO_SUPPORTED OUTPUT XYLO_IPO_MESSAGE LANGUAGES CXX)
  if(XYLO_IPO_SUPPORTED)
    set(CMAKE_INTERPROCEDURAL_OPTIMIZATION ON)
    # Seen whole, GCC 12 flags a size in OpenVDB's LeafManager (an unreachable branch) as too large.
    add_link_options(-Wno-alloc-size-larger-than)
  else()
    message(STATUS "xylo: no link-time optimisation (${XYLO_IPO_MESSAGE})")
  endif()
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

# Order matters: TBB's own config first, so that OpenVDB's FindTBB does not define TBB::tbb
# before anything else looks for it (Ceres' SuiteSparse look-up then fails on the clash).
find_package(Threads REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(Ceres REQUIRED)  # before OpenVDB: its FindTBB would otherwise clash with Ceres' look-ups
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)
find_package(tomlplusplus CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
# Image files (xylo_image). OpenEXR 3.1's config does not pass Imath's include path on by itself:
# Imath is found (and linked) too.
find_package(Imath CONFIG REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
find_package(PNG REQUIRED)
find_package(GIF REQUIRED)
# Fit plots (xylo_fit): cairo draws the curves and, through fontconfig, the text.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)  # content hashes and file digests of .vdb files
# Part meshes (xylo_cut): CGAL's mesh processing (fairing and bounding boxes need Eigen), glTF.
find_package(CGAL CONFIG REQUIRED)
find_package(Eigen3 CONFIG REQUIRED)
find_package(TinyGLTF CONFIG REQUIRED)
find_package(tinyobjloader CONFIG REQUIRED)  # an OBJ's UVs (CGAL's reader drops them)
# OpenVDB recommends a concurrent allocator; a bake allocates hundreds of thousands of leaf
# nodes from several threads. Linked into the programs (xylo and the benchmark's reference
# tool alike), it replaces malloc process-wide.
if(XYLO_SANITIZE STREQUAL "")
  find_library(XYLO_JEMALLOC NAMES jemalloc REQUIRED)
else()
  set(XYLO_JEMALLOC "")
endif()

add_compile_options(-Wall -Wextra -Wpedantic)
# xylo's own code compiles without a warning under Debian 12's g++ 12: there a warning is an error
# (CI builds so). Another compiler's new warnings need not stop a user's build: -DXYLO_WERROR=OFF.
# The dependencies' headers come through imported targets, as system headers: never warned about.
option(XYLO_WERROR "treat warnings in xylo's own code as errors (g++)" ON)
if(XYLO_WERROR AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Werror)
endif()
# Same voxels on every machine: no fused multiply-add contraction (baseline x86-64 has none, and
# contracting would make results depend on the CPU). No errno from libm lets sqrt/floor inline.
add_compile_options(-ffp-contract=off -fno-math-errno)

add_subdirectory(lib)
add_subdirectory(tools)
if(XYLO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(XYLO_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(XYLO_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
