# Baking the field into sparse OpenVDB grids: the leaves of a region evaluated in parallel, the
# grids and their metadata, the estimate of a bake's voxels, memory and file.
add_library(xylo_bake STATIC
  bake.cpp
  leaf_bake.cpp
  estimate.cpp)
target_link_libraries(xylo_bake PUBLIC xylo_field xylo_vdb TBB::tbb PRIVATE nlohmann_json::nlohmann_json)
