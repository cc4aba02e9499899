# Cutting parts from the log: meshes read, cleaned, checked and repaired (CGAL, in
# mesh_intake.cpp, mesh_read.cpp and obb.cpp only: its headers take ~40 s and 1.4 GB per translation unit), placed by
# sawing pattern, baked into part grids, listed and drawn; tetrahedral FE meshes (the tetgen program
# in a child process, never libtet: tet_mesh.cpp) with per-element material axes (fe_mesh.cpp). Linked by the command line and the
# cut tests only. Surface textures (surface_texture.cpp): UV atlases and texels baked from the field, written as
# glTF (gltf_out.cpp), OBJ + MTL + PNG and OpenEXR maps (obj_out.cpp).
# The mesh intake (read, clean, check, repair) as objects of its own, so that the fuzz target of
# the mesh readers (tests/fuzz/fuzz_mesh.cpp) links it without the rest of cutting.
add_library(xylo_mesh_intake OBJECT
  mesh.cpp
  mesh_intake.cpp
  mesh_read.cpp
  mesh_rebuild.cpp)
target_link_libraries(xylo_mesh_intake PUBLIC xylo_bake PRIVATE CGAL::CGAL Eigen3::Eigen TinyGLTF::TinyGLTF
                                                                 tinyobjloader::tinyobjloader)
target_compile_definitions(xylo_mesh_intake PRIVATE CGAL_EIGEN3_ENABLED)
set_target_properties(xylo_mesh_intake PROPERTIES INTERPROCEDURAL_OPTIMIZATION OFF)
add_library(xylo_cut STATIC
  $<TARGET_OBJECTS:xylo_mesh_intake>
  shapes.cpp
  obb.cpp
  placement.cpp
  part_bake.cpp
  layout.cpp
  cut.cpp
  tet_mesh.cpp
  fe_mesh.cpp
  surface_texture.cpp
  gltf_out.cpp
  obj_out.cpp)
target_link_libraries(xylo_cut PUBLIC xylo_bake xylo_image PRIVATE CGAL::CGAL Eigen3::Eigen TinyGLTF::TinyGLTF tinyobjloader::tinyobjloader PkgConfig::CAIRO
                                                tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
# Fairing (hole filling) and the oriented bounding box need Eigen: without CGAL_EIGEN3_ENABLED a
# static assertion in CGAL's fair.h stops the build.
target_compile_definitions(xylo_cut PRIVATE CGAL_EIGEN3_ENABLED)
# No link-time optimisation here: nothing of the field's inner loop lives in this library (it
# calls bakeLeaves and the field, which keep theirs), and CGAL's code as LTO bytecode makes every
# program that links it take minutes longer to link.
set_target_properties(xylo_cut PROPERTIES INTERPROCEDURAL_OPTIMIZATION OFF)
