# Finite-element meshes of a part: TetGen's tetrahedra (the tetgen program in a child process,
# never libtet: tet_mesh.cpp) with the wood's material axes per element from the field, written as
# VTK (.vtu) and CalculiX / Abaqus input (.inp).
add_library(xylo_fe STATIC
  tet_mesh.cpp
  fe_mesh.cpp)
target_link_libraries(xylo_fe PUBLIC xylo_mesh xylo_field PRIVATE TBB::tbb)
set_target_properties(xylo_fe PROPERTIES INTERPROCEDURAL_OPTIMIZATION OFF)
