# libFuzzer targets (clang only: configure with CXX=clang++ -DXYLO_FUZZ=ON; scripts/fuzz.sh does
# it all, in build-asan/ beside the ASan + UBSan test build). Every library is built with
# -fsanitize=fuzzer-no-link,address,undefined so that the fuzzer sees coverage in the code under
# test; each target links -fsanitize=fuzzer.
function(xylo_fuzz_target target)
  add_executable(${target} ${target}.cpp ${ARGN})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endfunction()
xylo_fuzz_target(fuzz_config)
target_link_libraries(fuzz_config PRIVATE xylo_config)
xylo_fuzz_target(fuzz_rings)
target_link_libraries(fuzz_rings PRIVATE xylo_config)
# The digest scan alone (bake/vdb_hash.cpp), without the rest of the bake library.
xylo_fuzz_target(fuzz_vdb_digest ${PROJECT_SOURCE_DIR}/lib/xylo/bake/vdb_hash.cpp)
target_include_directories(fuzz_vdb_digest PRIVATE ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(fuzz_vdb_digest PRIVATE xylo_core OpenVDB::openvdb TBB::tbb PkgConfig::XXHASH)
xylo_fuzz_target(fuzz_vdb_read)
target_link_libraries(fuzz_vdb_read PRIVATE xylo_bake)
xylo_fuzz_target(fuzz_manifest)
target_link_libraries(fuzz_manifest PRIVATE xylo_bake)
xylo_fuzz_target(fuzz_profile)
target_link_libraries(fuzz_profile PRIVATE xylo_fit)
xylo_fuzz_target(fuzz_image)
target_link_libraries(fuzz_image PRIVATE xylo_fit xylo_image)
# The mesh intake's objects alone, without the rest of xylo_cut (a shorter build in CI).
xylo_fuzz_target(fuzz_mesh $<TARGET_OBJECTS:xylo_mesh_intake>)
target_link_libraries(fuzz_mesh PRIVATE xylo_bake CGAL::CGAL TinyGLTF::TinyGLTF tinyobjloader::tinyobjloader)
