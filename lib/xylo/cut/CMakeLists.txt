# Cutting parts from the log: placed by sawing pattern or explicitly, packed without overlap,
# baked into part grids, listed (cutlist.json) and drawn (the layout), with each part's textures
# (texture/) and FE meshes (fe/) as asked.
add_library(xylo_cut STATIC
  placement.cpp
  part_bake.cpp
  layout.cpp
  log_fit.cpp
  cutlist.cpp
  cut.cpp)
target_link_libraries(xylo_cut PUBLIC xylo_mesh xylo_bake xylo_texture xylo_fe
                               PRIVATE xylo_plot PkgConfig::CAIRO tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
# No link-time optimisation here: nothing of the field's inner loop lives in this library (it
# calls bakeLeaves and the field, which keep theirs).
set_target_properties(xylo_cut PROPERTIES INTERPROCEDURAL_OPTIMIZATION OFF)
