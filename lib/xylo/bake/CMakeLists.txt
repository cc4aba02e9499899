# Baking the field into sparse OpenVDB grids; .vdb files written whole, read with clear errors;
# NanoVDB files for GPU renderers.
add_library(xylo_bake STATIC
  bake.cpp
  leaf_bake.cpp
  estimate.cpp
  vdb_io.cpp
  vdb_hash.cpp
  nanovdb_io.cpp
  info.cpp
  shard.cpp)
target_link_libraries(xylo_bake PUBLIC xylo_field OpenVDB::openvdb TBB::tbb nlohmann_json::nlohmann_json PRIVATE PkgConfig::XXHASH)
# NanoVDB (header-only, Debian's libnanovdb-dev): its converter runs its loops on TBB.
set_source_files_properties(nanovdb_io.cpp PROPERTIES COMPILE_DEFINITIONS NANOVDB_USE_TBB)
