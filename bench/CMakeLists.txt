# Benchmarks: the bake against its limit (copy + rewrite of its own output).
add_executable(copy_write copy_write.cpp)
target_link_libraries(copy_write PRIVATE xylo_vdb ${XYLO_JEMALLOC})  # as xylo
add_executable(field_speed field_speed.cpp)
target_link_libraries(field_speed PRIVATE xylo_model TBB::tbb)
add_executable(fit_speed fit_speed.cpp)
target_link_libraries(fit_speed PRIVATE xylo_fit)
