# The one wood field: what the wood is at a point, a lattice or a list of points.
add_library(xylo_field STATIC
  wood_field.cpp
  knots_in_log.cpp)
target_link_libraries(xylo_field PUBLIC xylo_model xylo_shade)
