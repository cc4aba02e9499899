# Tests: model and config (fast, no OpenVDB), bake (OpenVDB), and the CLI (Python, real binary).
find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

add_executable(xylo_model_tests
  test_config.cpp
  test_rings.cpp
  test_grain.cpp
  test_field.cpp
  test_vessels.cpp
  test_rays.cpp
  test_ring_series.cpp
  test_knots.cpp
  test_knot_field.cpp)
target_link_libraries(xylo_model_tests PRIVATE xylo_field GTest::gmock GTest::gtest_main)
target_compile_definitions(xylo_model_tests PRIVATE XYLO_CONFIGS_DIR="${PROJECT_SOURCE_DIR}/configs"
                                                    XYLO_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(xylo_model_tests DISCOVERY_TIMEOUT 60)

# .vdb integrity: hashes, verification, the child reader (xylo itself), stale temporaries.
add_executable(xylo_integrity_tests test_integrity.cpp)
target_link_libraries(xylo_integrity_tests PRIVATE xylo_bake xylo_vdb GTest::gtest_main)
target_compile_definitions(xylo_integrity_tests PRIVATE XYLO_BIN="$<TARGET_FILE:xylo>"
                                                        XYLO_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
add_dependencies(xylo_integrity_tests xylo)
gtest_discover_tests(xylo_integrity_tests DISCOVERY_TIMEOUT 60)

# A bake's content hash, printed: the same in every build and for every thread count
# (scripts/sanitize.sh and scripts/test.sh compare the normal build's with the sanitized ones').
add_executable(bake_hash bake_hash.cpp)
target_link_libraries(bake_hash PRIVATE xylo_bake)

add_executable(xylo_bake_tests test_bake.cpp test_leaf_bake.cpp test_shard.cpp)
target_link_libraries(xylo_bake_tests PRIVATE xylo_bake xylo_shard GTest::gtest_main)
# The shard tests' damaged file goes through xylo's child reader: the xylo of the same build (not
# a dependency, so that the quick sanitizer run builds the tests without the whole program; it
# leaves that test out).
target_compile_definitions(xylo_bake_tests PRIVATE XYLO_BIN="$<TARGET_FILE:xylo>"
                                                   XYLO_MANIFEST_CORPUS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/manifest")
gtest_discover_tests(xylo_bake_tests DISCOVERY_TIMEOUT 60)

# Image files and LIC; giflib (to read GIFs back), OpenEXR (to write a HALF file) and TBB
# (to pin the thread count) directly.
add_executable(xylo_image_tests test_image.cpp)
target_link_libraries(xylo_image_tests PRIVATE xylo_image GIF::GIF OpenEXR::OpenEXR Imath::Imath TBB::tbb GTest::gtest_main)
target_compile_definitions(xylo_image_tests PRIVATE XYLO_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(xylo_image_tests DISCOVERY_TIMEOUT 60)

add_executable(xylo_shade_tests test_marschner.cpp)
target_link_libraries(xylo_shade_tests PRIVATE xylo_shade GTest::gtest_main)
gtest_discover_tests(xylo_shade_tests DISCOVERY_TIMEOUT 60)

# The command line, through the built binary (Debian's python3 sees python3-openvdb).
find_program(XYLO_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
# In a sanitizer build (scripts/sanitize.sh) the tests know it (no address-space limits on xylo)
# and have three times as long (ASan's xylo takes two to three times the normal one's).
set(XYLO_TEST_ENV "XYLO_BIN=$<TARGET_FILE:xylo>;PYTHONDONTWRITEBYTECODE=1")
set(XYLO_TIME_SCALE 1)
if(NOT XYLO_SANITIZE STREQUAL "")
  string(APPEND XYLO_TEST_ENV ";XYLO_SANITIZED=1")
  set(XYLO_TIME_SCALE 3)
endif()
math(EXPR XYLO_CLI_TIMEOUT "600 * ${XYLO_TIME_SCALE}")
math(EXPR XYLO_RELIABILITY_TIMEOUT "900 * ${XYLO_TIME_SCALE}")
# One CTest test per module, so that CTest spreads them over the cores with the rest; COST (their
# seconds on 2 cores) starts the long ones first on a fresh clone, which has no timings of its own.
foreach(module_cost test_cli:40 test_slice_cli:8 test_fit_cli:12 test_cut_cli:25 test_figures:6 test_blender:25
                    test_bad_input:15 test_shard_cli:20 test_knots_cli:6)
  string(REPLACE ":" ";" mc "${module_cost}")
  list(GET mc 0 module)
  list(GET mc 1 cost)
  string(REPLACE "test_" "" short "${module}")
  add_test(NAME cli.${short} COMMAND ${XYLO_SYSTEM_PYTHON} -m unittest -v ${module}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/cli)
  set_tests_properties(cli.${short} PROPERTIES ENVIRONMENT "${XYLO_TEST_ENV}" TIMEOUT ${XYLO_CLI_TIMEOUT} COST ${cost})
endforeach()
# Damaged files never accepted, killed bakes leave no debris (issue 17): beside the CLI suite, so
# that CTest runs the two at once.
add_test(NAME reliability COMMAND ${XYLO_SYSTEM_PYTHON} -m unittest -v test_reliability
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/cli)
set_tests_properties(reliability PROPERTIES ENVIRONMENT "${XYLO_TEST_ENV}" TIMEOUT ${XYLO_RELIABILITY_TIMEOUT} COST 100)
# The docs stand on their own: no reference outside the repository, every link and cited path,
# section and equation of docs/model.md there (git ls-files; no build needed).
add_test(NAME docs COMMAND ${XYLO_SYSTEM_PYTHON} -m unittest -v test_docs
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/cli)
# The tree is what docs/architecture.md says: each folder includes and links only what its row names.
add_test(NAME architecture COMMAND ${XYLO_SYSTEM_PYTHON} -m unittest -v test_architecture
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/cli)
# The Slurm scripts end to end on a private cluster (a shard killed once, retried, merged; skipped
# when Slurm is not installed). Its cluster takes free ports of its own: no RUN_SERIAL.
add_test(NAME slurm COMMAND ${XYLO_SYSTEM_PYTHON} -m unittest -v test_slurm
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/cli)
math(EXPR XYLO_SLURM_TIMEOUT "300 * ${XYLO_TIME_SCALE}")
set_tests_properties(slurm PROPERTIES ENVIRONMENT "${XYLO_TEST_ENV}" TIMEOUT ${XYLO_SLURM_TIMEOUT} COST 30
                     RESOURCE_LOCK slurm)

add_executable(xylo_slice_tests test_slice.cpp)
target_link_libraries(xylo_slice_tests PRIVATE xylo_slice xylo_image GTest::gtest_main)
gtest_discover_tests(xylo_slice_tests DISCOVERY_TIMEOUT 60)

# Fit plots; cairo directly, to read the PNGs back.
add_executable(xylo_plot_tests test_plot.cpp)
target_link_libraries(xylo_plot_tests PRIVATE xylo_plot PkgConfig::CAIRO GTest::gtest_main)
gtest_discover_tests(xylo_plot_tests DISCOVERY_TIMEOUT 60)

add_executable(xylo_fit_tests test_fit.cpp)
target_link_libraries(xylo_fit_tests PRIVATE xylo_fit GTest::gtest_main)
gtest_discover_tests(xylo_fit_tests DISCOVERY_TIMEOUT 60)

# Face images to grain profiles; xylo_slice makes the test faces.
add_executable(xylo_image_profile_tests test_image_profile.cpp)
target_link_libraries(xylo_image_profile_tests PRIVATE xylo_fit xylo_slice xylo_image GTest::gtest_main)
gtest_discover_tests(xylo_image_profile_tests DISCOVERY_TIMEOUT 60)

# Part meshes: intake (read, clean, check, repair: mesh/, CGAL inside) and cutting (cut/).
# The intake alone, without cutting: the quick sanitizer run in CI builds it so.
add_executable(xylo_mesh_tests test_mesh_intake.cpp)
target_link_libraries(xylo_mesh_tests PRIVATE xylo_mesh GTest::gmock GTest::gtest_main)
target_include_directories(xylo_mesh_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/fuzz)
target_compile_definitions(xylo_mesh_tests PRIVATE XYLO_MESH_CORPUS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/mesh")
gtest_discover_tests(xylo_mesh_tests DISCOVERY_TIMEOUT 60)
add_executable(xylo_cut_tests test_cut.cpp)
target_link_libraries(xylo_cut_tests PRIVATE xylo_cut GTest::gmock GTest::gtest_main)
gtest_discover_tests(xylo_cut_tests DISCOVERY_TIMEOUT 60)

# Finite-element meshes: the tetgen program in a child process, material frames, .vtu read back by
# Debian's meshio, and CalculiX (ccx) solving cantilevers cut along and across the grain.
add_executable(xylo_fe_tests test_fe.cpp)
target_link_libraries(xylo_fe_tests PRIVATE xylo_cut GTest::gmock GTest::gtest_main)
gtest_discover_tests(xylo_fe_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# Surface textures: atlases of a part's mesh (xylo's charts, or its own UVs) and texels baked from the
# field, checked against slices and single-point queries; .glb, OBJ and EXR outputs.
add_executable(xylo_texture_tests test_texture.cpp test_gltf.cpp test_own_uvs.cpp)
target_link_libraries(xylo_texture_tests PRIVATE xylo_cut xylo_slice GTest::gmock GTest::gtest_main)
gtest_discover_tests(xylo_texture_tests DISCOVERY_TIMEOUT 60)
target_compile_definitions(xylo_texture_tests PRIVATE XYLO_TESTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(xylo_texture_tests PRIVATE TinyGLTF::TinyGLTF)

# A log fitted to a block's faces: synthetic blocks cut from known logs, their faces rendered.
add_executable(xylo_block_tests test_block_fit.cpp)
target_link_libraries(xylo_block_tests PRIVATE xylo_block GTest::gtest_main)
gtest_discover_tests(xylo_block_tests DISCOVERY_TIMEOUT 60)
