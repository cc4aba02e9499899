# Meshes as users have them: read (OBJ, PLY, OFF, STL, glTF), cleaned, checked, repaired, and their
# oriented boxes; simple solids. No wood here. CGAL is behind this interface (mesh_intake.cpp,
# mesh_read.cpp and obb.cpp include it): its headers take ~40 s and 1.4 GB per translation unit
# (CGAL 5.5's Polygon_mesh_processing).
add_library(xylo_mesh STATIC
  mesh.cpp
  mesh_coarsen.cpp
  mesh_intake.cpp
  mesh_read.cpp
  mesh_rebuild.cpp
  obb.cpp
  shapes.cpp)
target_link_libraries(xylo_mesh PUBLIC xylo_core PRIVATE OpenVDB::openvdb CGAL::CGAL Eigen3::Eigen TinyGLTF::TinyGLTF
                                                        tinyobjloader::tinyobjloader)
# Fairing (hole filling) and the oriented bounding box need Eigen: without CGAL_EIGEN3_ENABLED a
# static assertion in CGAL's fair.h stops the build.
target_compile_definitions(xylo_mesh PRIVATE CGAL_EIGEN3_ENABLED)
# No link-time optimisation: CGAL's code as LTO bytecode makes every program that links it take
# minutes longer to link, and nothing of the field's inner loop lives here.
set_target_properties(xylo_mesh PROPERTIES INTERPROCEDURAL_OPTIMIZATION OFF)
