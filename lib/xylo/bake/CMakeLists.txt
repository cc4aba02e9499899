# Baking the field into sparse OpenVDB grids; .vdb files written whole, read with clear errors.
add_library(xylo_bake STATIC
  bake.cpp
  leaf_bake.cpp
  estimate.cpp
  vdb_io.cpp
  info.cpp)
target_link_libraries(xylo_bake PUBLIC xylo_field OpenVDB::openvdb TBB::tbb nlohmann_json::nlohmann_json)
