# libFuzzer targets (clang only: configure with CXX=clang++ -DXYLO_FUZZ=ON; scripts/fuzz.sh does
# it all). Every library is built with -fsanitize=fuzzer-no-link,address,undefined so that the
# fuzzer sees coverage in the code under test; each target links -fsanitize=fuzzer.
foreach(target fuzz_config fuzz_rings)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE xylo_config)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
# The digest scan alone (bake/vdb_hash.cpp), without the rest of the bake library.
add_executable(fuzz_vdb_digest fuzz_vdb_digest.cpp ${PROJECT_SOURCE_DIR}/lib/xylo/bake/vdb_hash.cpp)
target_include_directories(fuzz_vdb_digest PRIVATE ${PROJECT_SOURCE_DIR}/lib)
target_link_libraries(fuzz_vdb_digest PRIVATE xylo_core OpenVDB::openvdb TBB::tbb PkgConfig::XXHASH)
target_link_options(fuzz_vdb_digest PRIVATE -fsanitize=fuzzer)
