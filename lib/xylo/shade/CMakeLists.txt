# Shading models: the dive angle, eq. 4 and its 3D form, and Marschner et al. 2005.
add_library(xylo_shade STATIC
  shading.cpp
  marschner.cpp)
target_link_libraries(xylo_shade PUBLIC xylo_core)
