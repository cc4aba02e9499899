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
# The .vdb format alone (vdb/: the digest scan, the reader), without the bake.
xylo_fuzz_target(fuzz_vdb_digest)
target_link_libraries(fuzz_vdb_digest PRIVATE xylo_vdb)
xylo_fuzz_target(fuzz_vdb_read)
target_link_libraries(fuzz_vdb_read PRIVATE xylo_vdb)
xylo_fuzz_target(fuzz_manifest)
target_link_libraries(fuzz_manifest PRIVATE xylo_shard)
xylo_fuzz_target(fuzz_profile)
target_link_libraries(fuzz_profile PRIVATE xylo_fit)
xylo_fuzz_target(fuzz_image)
target_link_libraries(fuzz_image PRIVATE xylo_fit xylo_image)
# The mesh intake (mesh/) alone, without cutting (a shorter build in CI).
xylo_fuzz_target(fuzz_mesh)
target_link_libraries(fuzz_mesh PRIVATE xylo_mesh TBB::tbb)
