# Surface textures of a part: the UV atlas of its mesh and texels baked from the field over it,
# written as glTF (.glb), OBJ + MTL + PNG and OpenEXR maps.
add_library(xylo_texture STATIC
  atlas.cpp
  surface_texture.cpp
  gltf_out.cpp
  obj_out.cpp)
target_link_libraries(xylo_texture PUBLIC xylo_mesh xylo_field xylo_image PRIVATE TinyGLTF::TinyGLTF TBB::tbb)
set_target_properties(xylo_texture PROPERTIES INTERPROCEDURAL_OPTIMIZATION OFF)
