# Benchmarks: the bake against its limit (copy + rewrite of its own output).
add_executable(copy_write copy_write.cpp)
target_link_libraries(copy_write PRIVATE xylo_bake ${XYLO_JEMALLOC})  # as xylo
add_executable(field_speed field_speed.cpp)
target_link_libraries(field_speed PRIVATE xylo_field TBB::tbb)
add_executable(fit_speed fit_speed.cpp)
target_link_libraries(fit_speed PRIVATE xylo_fit)
# Two outputs compared by content (grids leaf by leaf, EXR channels), bit for bit.
add_executable(same_outputs same_outputs.cpp)
target_link_libraries(same_outputs PRIVATE xylo_vdb xylo_image)
# Surface textures against slices at the same footprint, in one run.
add_executable(texture_speed texture_speed.cpp)
target_link_libraries(texture_speed PRIVATE xylo_cut xylo_slice ${XYLO_JEMALLOC})  # as xylo
target_compile_definitions(texture_speed PRIVATE XYLO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")


# The quick form of every benchmark, in CTest beside the tests (label bench): it proves each script
# and its reference tool still run; the machine is shared, so nothing asserts on times (full runs'
# figures are in the README). COST starts the long ones early on a fresh clone.
if(XYLO_BUILD_TESTS)
  find_program(XYLO_BENCH_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  add_test(NAME bench.bake COMMAND ${XYLO_BENCH_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/bench_bake.py
                                   --build ${CMAKE_BINARY_DIR} --quick --repeats 1)
  add_test(NAME bench.fit COMMAND fit_speed --quick)
  add_test(NAME bench.cut COMMAND ${XYLO_BENCH_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/bench_cut.py
                                  --build ${CMAKE_BINARY_DIR} --quick)
  # The point list gives the lattice's values; textures against slices, small.
  add_test(NAME bench.field COMMAND field_speed ${PROJECT_SOURCE_DIR}/configs/default.toml 1 1 list)
  add_test(NAME bench.texture COMMAND texture_speed ${PROJECT_SOURCE_DIR}/configs/default.toml 1 1 1 leg)
  add_test(NAME bench.hash COMMAND ${XYLO_BENCH_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/bench_hash.py
                                   --build ${CMAKE_BINARY_DIR} --quick)
  # A block fit of six real 256² faces (CN03, the rings found in its photos: the quickest).
  add_test(NAME bench.block COMMAND ${XYLO_BENCH_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/bench_block_fit.py
                                    --build ${CMAKE_BINARY_DIR} --quick)
  # A private Slurm cluster, 1 and 2 shards.
  add_test(NAME bench.slurm COMMAND ${XYLO_BENCH_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/bench_slurm.py
                                    --build ${CMAKE_BINARY_DIR} --quick)
  foreach(name_cost bake:16 fit:1 cut:3 field:1 texture:1 hash:1 block:10 slurm:35)
    string(REPLACE ":" ";" nc "${name_cost}")
    list(GET nc 0 name)
    list(GET nc 1 cost)
    set_tests_properties(bench.${name} PROPERTIES LABELS bench COST ${cost} TIMEOUT 600
                                                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  endforeach()
  # Its private Slurm cluster and the slurm test's share munged: one at a time.
  set_tests_properties(bench.slurm PROPERTIES RESOURCE_LOCK slurm)
endif()
