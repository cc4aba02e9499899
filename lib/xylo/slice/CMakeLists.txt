# Slicing: the sources (a config's field, a .vdb's grids) and the loop that samples a plane.
add_library(xylo_slice STATIC
  source.cpp
  slice.cpp)
target_link_libraries(xylo_slice PUBLIC xylo_shard xylo_image xylo_shade TBB::tbb)
