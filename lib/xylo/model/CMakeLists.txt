# The wood model: growth layers, grain, fibre cells, vessels and rays (light: nothing heavy).
add_library(xylo_model STATIC
  rings.cpp
  grain.cpp
  fiber_cells.cpp
  random.cpp
  vessels.cpp
  rays.cpp
  knots.cpp
  layer_shift.cpp)
target_link_libraries(xylo_model PUBLIC xylo_config)
