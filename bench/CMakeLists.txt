# Benchmarks: the bake against its limit (copy + rewrite of its own output).
add_executable(copy_write copy_write.cpp)
target_link_libraries(copy_write PRIVATE xylo_bake ${XYLO_JEMALLOC})  # as xylo
add_executable(field_speed field_speed.cpp)
target_link_libraries(field_speed PRIVATE xylo_field TBB::tbb)
add_executable(fit_speed fit_speed.cpp)
target_link_libraries(fit_speed PRIVATE xylo_fit)
# Two outputs compared by content (grids leaf by leaf, EXR channels), bit for bit.
add_executable(same_outputs same_outputs.cpp)
target_link_libraries(same_outputs PRIVATE xylo_bake xylo_image)
# Surface textures against slices at the same footprint, in one run.
add_executable(texture_speed texture_speed.cpp)
target_link_libraries(texture_speed PRIVATE xylo_cut xylo_slice ${XYLO_JEMALLOC})  # as xylo
target_compile_definitions(texture_speed PRIVATE XYLO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
