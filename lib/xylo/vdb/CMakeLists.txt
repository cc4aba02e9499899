# The .vdb format as xylo writes and reads it: files written whole with content hashes and a
# digest, read with clear errors, described (info), verified; NanoVDB files for GPU renderers.
# No wood here: any OpenVDB grids.
add_library(xylo_vdb STATIC
  vdb_io.cpp
  vdb_hash.cpp
  nanovdb_io.cpp
  info.cpp)
target_link_libraries(xylo_vdb PUBLIC xylo_core OpenVDB::openvdb TBB::tbb nlohmann_json::nlohmann_json
                               PRIVATE PkgConfig::XXHASH)
# NanoVDB (header-only, Debian's libnanovdb-dev): its converter runs its loops on TBB.
set_source_files_properties(nanovdb_io.cpp PROPERTIES COMPILE_DEFINITIONS NANOVDB_USE_TBB)
